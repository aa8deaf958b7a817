//! The film with its contact ring ([`super::contact::FilmWithRing`]) and the laws of a rotor's
//! bearings ([`super::build_all`]).

use super::contact::{ContactLaw, FilmWithRing};
use super::test_support::{jac_err, st, uniform};
use super::{build, build_all, Bearing, JournalState};
use crate::model::{BearingSpec, ContactRingSpec};

const C: f64 = 1e-4;

fn short(node: usize) -> BearingSpec {
    serde_json::from_str(&format!(
        r#"{{"kind": "short", "node": {node}, "radius": 0.025, "length": 0.01, "clearance": {C}, "viscosity": 0.01}}"#
    ))
    .unwrap()
}

fn ring(node: usize) -> ContactRingSpec {
    serde_json::from_str(&format!(
        r#"{{"node": {node}, "clearance": {C}, "stiffness": 1e8, "damping": 200, "friction": 0.1, "radius": 0.025}}"#
    ))
    .unwrap()
}

fn joined() -> FilmWithRing {
    FilmWithRing::new(build(&short(1)).unwrap().unwrap(), &ring(1)).unwrap()
}

/// Central differences of the force over (x, y, vx, vy).
fn fd(law: &dyn Bearing, s: &JournalState, speed: f64) -> [[f64; 4]; 2] {
    let x0 = [s.x, s.y, s.vx, s.vy];
    let h = [1e-11, 1e-11, 1e-8, 1e-8];
    let mut jac = [[0.0; 4]; 2];
    for j in 0..4 {
        let at = |sign: f64| {
            let mut x = x0;
            x[j] += sign * h[j];
            law.force(&st(x[0], x[1], x[2], x[3]), speed).unwrap()
        };
        let (p, m) = (at(1.0), at(-1.0));
        for i in 0..2 {
            jac[i][j] = (p[i] - m[i]) / (2.0 * h[j]);
        }
    }
    jac
}

#[test]
fn film_with_ring_has_the_exact_jacobian_inside_and_beyond_the_hold() {
    let law = joined();
    let mut u = uniform(3);
    let mut checked = 0;
    for ratio in [0.5, 0.9, 0.985, 1.003, 1.02] {
        for _ in 0..20 {
            let a = std::f64::consts::PI * u();
            let r = ratio * C;
            let s = st(
                r * a.cos(),
                r * a.sin(),
                0.04 * u() - 0.02,
                0.04 * u() - 0.02,
            );
            let fj = law.force_jacobian(&s, 400.0).unwrap();
            // away from the hold radius and the ring's onset, where the Jacobian jumps
            if (r - 0.98 * C).abs() < 1e-9 || (r - C).abs() < 1e-9 {
                continue;
            }
            let err = jac_err(&fj.jac, &fd(&law, &s, 400.0));
            assert!(err < 1e-5, "ratio {ratio}: relative Jacobian error {err:e}");
            checked += 1;
        }
    }
    assert!(checked >= 90, "{checked}");
}

#[test]
fn film_with_ring_is_the_film_inside_and_continuous_at_the_hold() {
    let law = joined();
    let film = build(&short(1)).unwrap().unwrap();
    let s = st(0.6 * C, -0.3 * C, 0.01, -0.02);
    assert_eq!(
        law.force(&s, 300.0).unwrap(),
        film.force(&s, 300.0).unwrap()
    );
    let (a, eps) = (0.7_f64, 1e-9);
    let at = |r: f64| {
        law.force(&st(r * a.cos(), r * a.sin(), 0.01, 0.0), 300.0)
            .unwrap()
    };
    let (inside, outside) = (at(0.98 * C * (1.0 - eps)), at(0.98 * C * (1.0 + eps)));
    let scale = inside[0].hypot(inside[1]);
    let jump = (inside[0] - outside[0]).hypot(inside[1] - outside[1]) / scale;
    assert!(jump < 1e-5, "relative jump {jump:e} at the hold radius");
    // beyond the wall the film is held and the ring pushes back: a finite force, no error,
    // the ring's part growing with the penetration
    let deep = at(1.05 * C);
    let ring = ContactLaw::from_spec(&ring(1)).unwrap();
    let ring_part = ring.force(
        &st(1.05 * C * a.cos(), 1.05 * C * a.sin(), 0.01, 0.0),
        300.0,
    );
    let ring_part = ring_part.unwrap();
    assert!(deep.iter().all(|f| f.is_finite()));
    assert!(ring_part[0].hypot(ring_part[1]) > 0.9 * 1e8 * 0.05 * C);
    assert!(law.has_contact() && law.wall().is_infinite());
}

#[test]
fn a_ring_joins_the_film_at_its_node_in_the_film_s_place() {
    let specs = vec![
        BearingSpec::Contact(ring(3)),
        short(1),
        BearingSpec::Contact(ring(1)),
        short(5),
        BearingSpec::Contact(ring(7)),
    ];
    let laws = build_all(&specs).unwrap();
    let order: Vec<(usize, String)> = laws.iter().map(|(i, l)| (*i, l.name())).collect();
    let names: Vec<&str> = order.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(
        order.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
        [0, 1, 3, 4]
    );
    assert!(names[0].starts_with("contact ring at node 3"), "{names:?}");
    assert!(names[1].ends_with("with its contact ring"), "{names:?}");
    assert!(!names[2].contains("contact"), "{names:?}");
    assert!(names[3].starts_with("contact ring at node 7"), "{names:?}");
}

#[test]
fn the_onset_is_resolved_only_within_its_tolerance() {
    let law = ContactLaw::from_spec(&ring(0)).unwrap();
    let apart = st(0.99 * C, 0.0, 0.0, 0.0);
    let shallow = st(C * (1.0 + 0.5e-3), 0.0, 0.0, 0.0);
    let deep = st(C * (1.0 + 2e-3), 0.0, 0.0, 0.0);
    assert!(law.onset_resolved(&apart, &shallow));
    assert!(!law.onset_resolved(&apart, &deep));
    // in contact at both ends, any depth; the separation as the onset
    assert!(law.onset_resolved(&shallow, &deep) && law.onset_resolved(&deep, &shallow));
    assert!(law.onset_resolved(&shallow, &apart));
    assert!(!law.onset_resolved(&deep, &apart));
    assert!(law.onset_resolved(&apart, &apart));
}

#[test]
fn ring_spec_errors_name_the_field() {
    let bad = |edit: &dyn Fn(&mut ContactRingSpec)| {
        let mut s = ring(0);
        edit(&mut s);
        BearingSpec::Contact(s)
            .validate("bearings[0].")
            .unwrap_err()
    };
    let field = |e: crate::error::Error| match e {
        crate::error::Error::InvalidModel { field, .. } => field,
        e => panic!("{e}"),
    };
    assert_eq!(field(bad(&|s| s.clearance = -1.0)), "bearings[0].clearance");
    assert_eq!(field(bad(&|s| s.exponent = 4.0)), "bearings[0].exponent");
    assert_eq!(
        field(bad(&|s| s.hunt_crossley = 0.5)),
        "bearings[0].hunt_crossley"
    );
    assert_eq!(
        field(bad(&|s| s.film_eccentricity_limit = 1.0)),
        "bearings[0].film_eccentricity_limit"
    );
    assert_eq!(
        field(bad(&|s| s.offset[1] = f64::NAN)),
        "bearings[0].offset[1]"
    );
    assert_eq!(
        field(bad(&|s| s.onset_fraction = 0.0)),
        "bearings[0].onset_fraction"
    );
}

#[test]
fn films_with_rings_are_evaluated_in_the_short_lanes_inside_their_batch_radius() {
    use super::batch::{Batches, BearingBatch};
    use super::ForceJacobian;
    let laws: Vec<Box<dyn Bearing>> = vec![Box::new(joined()), Box::new(joined())];
    let refs: Vec<&dyn Bearing> = laws.iter().map(|l| l.as_ref()).collect();
    let batches = Batches::builtin(&refs, true);
    assert_eq!(
        batches.batches().len(),
        1,
        "the two films in one lane batch"
    );
    assert!(batches.single().is_empty());
    let batch = &batches.batches()[0];
    let mut out = [ForceJacobian::default(); 2];
    // inside: the lanes give the scalar law's numbers (to rounding); beyond the hold radius
    // (0.98 c): handed back
    let states = [
        st(0.5 * C, 0.2 * C, 0.01, 0.0),
        st(0.99 * C, 0.0, 0.0, 0.01),
    ];
    let mask = batch.eval(&states, 400.0, &[0.0, 0.0], &mut out);
    assert_eq!(mask, 0b10);
    let scalar = laws[0].force_jacobian(&states[0], 400.0).unwrap();
    let scale = scalar.force[0].hypot(scalar.force[1]);
    for i in 0..2 {
        assert!((out[0].force[i] - scalar.force[i]).abs() <= 1e-12 * scale);
    }
    assert!(jac_err(&out[0].jac, &scalar.jac) < 1e-12);
}
