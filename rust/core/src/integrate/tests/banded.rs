//! The band path against the dense one (the reference): steps, speed passes, generalized alpha,
//! external loads, tangents with parameter columns, and a scrambled DOF numbering that the band
//! ordering must undo.

use crate::fe::assemble::{assemble, Assembled, NonlinearBearing, Unbalance};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{LinearAlgebra, NewmarkOptions, Parameter, Stepper};
use crate::linalg::SparseMatrix;
use crate::model::{BearingSpec, Support};
use crate::reference::{table1_rotor, table1_spec};

/// The paper's Table 1 rotor (two shafts, a misaligned rigid coupling, four short bearings).
pub(super) fn table1() -> Assembled {
    table1_rotor(2e-6)
}

/// The Table 1 rotor with its outer bearings on support masses (pedestals on springs): the
/// bearing forces act on the relative motion and couple journal and support DOFs.
pub(super) fn table1_on_supports() -> Assembled {
    let mut spec = table1_spec(2e-6);
    spec.supports = vec![
        Support {
            mass: 2.0,
            kxx: 4e6,
            kyy: 6e6,
            cxx: 300.0,
            cyy: 300.0,
            ..Default::default()
        };
        2
    ];
    for (b, s) in [(0, 0), (3, 1)] {
        if let BearingSpec::Short(sb) = &mut spec.bearings[b] {
            sb.support = Some(s);
        }
    }
    assemble(&spec).unwrap()
}

fn opts(la: LinearAlgebra, rho_inf: f64) -> NewmarkOptions {
    NewmarkOptions {
        linear_algebra: la,
        rho_inf,
        ..Default::default()
    }
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = max_abs(b);
    max_abs_diff(a, b) / scale
}

#[test]
fn band_steps_equal_dense_steps() {
    let models = [
        ("short-bearing rotor", short_bearing_rotor()),
        ("Table 1 rotor", table1()),
        ("Table 1 rotor on supports", table1_on_supports()),
    ];
    let ramp = ramp_300_600();
    for (name, asm) in &models {
        for rho in [1.0, 0.8] {
            for profile in [SpeedProfile::Constant(500.0), ramp.clone()] {
                let h = 2.0 * std::f64::consts::PI / 500.0 / 128.0;
                let d = steps_from_rest(asm, opts(LinearAlgebra::Dense, rho), &profile, h, 400);
                let b = steps_from_rest(asm, opts(LinearAlgebra::Band, rho), &profile, h, 400);
                assert!(b.ops.band.is_some() && d.ops.band.is_none());
                let (eq, ev) = (rel_diff(b.q(), d.q()), rel_diff(b.v(), d.v()));
                eprintln!("{name}, rho_inf {rho}, {profile:?}: band vs dense after 400 steps: q {eq:.2e}, v {ev:.2e}");
                assert!(eq < 1e-9 && ev < 1e-9, "{name}: {eq:e} {ev:e}");
                assert_eq!(b.stats().steps, d.stats().steps);
            }
        }
    }
}

#[test]
fn band_tangent_equals_dense_tangent() {
    let asm = table1();
    for rho in [1.0, 0.8] {
        let h = 2.0 * std::f64::consts::PI / 500.0 / 64.0;
        let mut cols = Vec::new();
        for la in [LinearAlgebra::Dense, LinearAlgebra::Band] {
            let mut st =
                steps_from_rest(&asm, opts(la, rho), &SpeedProfile::Constant(500.0), h, 100);
            let mut batch = st
                .identity_batch(&[Parameter::Speed, Parameter::TimeScale])
                .unwrap();
            for _ in 0..32 {
                st.step().unwrap();
                st.apply_tangent(&mut batch).unwrap();
            }
            let c = batch.columns();
            cols.push(
                (0..c.ncols())
                    .flat_map(|j| (0..c.nrows()).map(move |i| c[(i, j)]))
                    .collect::<Vec<f64>>(),
            );
        }
        let e = rel_diff(&cols[1], &cols[0]);
        eprintln!("rho_inf {rho}: 32-step tangent with speed and time-scale columns, band vs dense: {e:.2e}");
        assert!(e < 1e-9, "{e:e}");
    }
}

/// `asm` with its DOFs renumbered by `p` (old -> new).
fn renumbered(asm: &Assembled, p: &[usize]) -> Assembled {
    let n = asm.n_dof;
    let perm = |a: &SparseMatrix| {
        let mut out = SparseMatrix::zeros(n, n);
        for (i, j, v) in a.iter() {
            out.add(p[i], p[j], v);
        }
        out
    };
    let mut gravity = vec![0.0; n];
    for i in 0..n {
        gravity[p[i]] = asm.gravity[i];
    }
    Assembled {
        spec: asm.spec.clone(),
        n_dof: n,
        node_dof: asm.node_dof.clone(),
        m: perm(&asm.m),
        g: perm(&asm.g),
        k: perm(&asm.k),
        c: perm(&asm.c),
        gravity,
        unbalances: asm
            .unbalances
            .iter()
            .map(|u| Unbalance {
                dof_x: p[u.dof_x],
                dof_y: p[u.dof_y],
                ..*u
            })
            .collect(),
        bearings: vec![],
        couplings: vec![],
    }
}

#[test]
fn scrambled_numbering_is_banded_again() {
    let base = shaft(12, 0.1, 0.03, 6, (5.0, 0.02, 0.04), (0.0, 0.0));
    let mut asm = base;
    asm.c = asm.k.map(|_, _, v| 1e-5 * v);
    for i in (1..asm.n_dof).step_by(4) {
        asm.gravity[i] = -9.81 * asm.m[(i, i)];
    }
    asm.unbalances.push(unbalance(6, 2e-5, 0.3));
    let n = asm.n_dof;
    // a fixed scramble: i -> (i * 17 + 5) mod n (17 is prime to n = 52)
    let p: Vec<usize> = (0..n).map(|i| (i * 17 + 5) % n).collect();
    let mut scr = renumbered(&asm, &p);
    for (node, law) in [(0usize, 1e-4), (12, 1e-4)] {
        asm.bearings
            .push(nonlinear(node, CubicBearing::new(5e6, 5e14, 1e6, 2e3, law)));
        let b = nonlinear(node, CubicBearing::new(5e6, 5e14, 1e6, 2e3, law));
        scr.bearings.push(NonlinearBearing {
            dof_x: p[b.dof_x],
            dof_y: p[b.dof_y],
            ..b
        });
    }
    let h = 2.0 * std::f64::consts::PI / 400.0 / 128.0;
    let profile = SpeedProfile::Constant(400.0);
    let d = steps_from_rest(&asm, opts(LinearAlgebra::Dense, 1.0), &profile, h, 300);
    let b = steps_from_rest(&scr, opts(LinearAlgebra::Band, 1.0), &profile, h, 300);
    let band = b.ops.band.as_ref().unwrap();
    assert!(
        !band.ord.is_identity() && band.b <= 8,
        "half bandwidth {} after reordering",
        band.b
    );
    let q: Vec<f64> = (0..n).map(|i| b.q()[p[i]]).collect();
    let e = rel_diff(&q, d.q());
    eprintln!(
        "scrambled numbering, band ({} wide) vs dense: {e:.2e}",
        band.b
    );
    assert!(e < 1e-9, "{e:e}");
}

#[test]
fn dense_operators_are_bounded_and_auto_picks_by_size() {
    assert!(!LinearAlgebra::Auto.banded(28));
    assert!(LinearAlgebra::Auto.banded(10_000));
    let asm = shaft(1300, 0.001, 0.03, 2, (1.0, 0.01, 0.01), (1e6, 10.0));
    let r = Stepper::new(&asm, opts(LinearAlgebra::Dense, 1.0));
    assert!(
        matches!(r, Err(crate::Error::InvalidModel { ref field, .. }) if field == "linear_algebra"),
        "{:?}",
        r.err()
    );
}
