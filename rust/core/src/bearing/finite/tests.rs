//! Tests of the finite bearing against references derived independently of the code: the
//! short-bearing (Ocvirk) and long-bearing (Sommerfeld) limits in closed form, the Raimondi &
//! Boyd (1958) tables, mesh convergence, finite differences of the Jacobian, the MR short bearing.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::bearing::mr::MrBearing;
use crate::bearing::short::tests::fd_check;
use crate::bearing::short::ShortBearing;
use crate::bearing::test_support::{assert_finite, jac_err, st, uniform};
use crate::error::Error;
use crate::model::ShortBearingSpec;
use proptest::prelude::*;
use std::f64::consts::PI;

/// The paper's Table 1 bearing geometry (R = 11.5 mm, L = 14 mm, c = 0.42 mm, mu = 0.2 Pa s).
pub(crate) fn table1(n_theta: usize, n_z: usize, cav: Cavitation) -> FiniteBearingSpec {
    let mut s = FiniteBearingSpec::plain(0, 11.5e-3, 14e-3, 0.42e-3, 0.2);
    s.n_theta = n_theta;
    s.n_z = n_z;
    s.cavitation = cav;
    s
}

fn with_ld(ld: f64, n_theta: usize, n_z: usize, cav: Cavitation) -> FiniteBearingSpec {
    let mut s = table1(n_theta, n_z, cav);
    s.length = ld * 2.0 * s.radius;
    s
}

fn short_of(s: &FiniteBearingSpec) -> ShortBearing {
    ShortBearing::new(&ShortBearingSpec {
        node: 0,
        support: None,
        radius: s.radius,
        length: s.length,
        clearance: s.clearance,
        viscosity: s.viscosity,
    })
    .unwrap()
}

fn rel(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1]) / b[0].hypot(b[1])
}

fn fit_exponent(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = (
        xs.iter().map(|v| v.ln()).collect(),
        ys.iter().map(|v| v.ln()).collect(),
    );
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// States (eps, angle, squeeze ratios) used throughout: static, radial and tangential squeeze.
fn sample_states(c: f64, om: f64) -> Vec<JournalState> {
    let v = c * om;
    vec![
        st(0.5 * c, 0.0, 0.0, 0.0),
        st(-0.2 * c, 0.55 * c, 0.1 * v, -0.05 * v),
        st(0.3 * c, -0.7 * c, -0.3 * v, 0.2 * v),
        st(0.05 * c, 0.02 * c, 0.4 * v, 0.1 * v),
    ]
}

#[test]
fn short_bearing_limit() {
    // Gumbel film against the closed-form Ocvirk pi-film: the relative difference is an end
    // effect of order (L/D)^2.
    let om = 300.0;
    for cav in [Cavitation::Gumbel] {
        let lds = [0.025, 0.05, 0.1];
        let mut worst = vec![0.0f64; lds.len()];
        for (k, &ld) in lds.iter().enumerate() {
            let spec = with_ld(ld, 1440, 8, cav);
            let fb = FiniteBearing::direct(&spec).unwrap();
            let sb = short_of(&spec);
            for s in sample_states(spec.clearance, om) {
                let a = fb.force(&s, om).unwrap();
                let b = sb.force(&s, om).unwrap();
                worst[k] = worst[k].max(rel(a, b));
            }
        }
        let p = fit_exponent(&lds, &worst);
        eprintln!("short limit ({cav:?}): rel. diff {worst:?} at L/D {lds:?}, exponent {p:.3}");
        assert!(worst[0] < 0.005, "{worst:?}");
        assert!((p - 2.0).abs() < 0.1, "exponent {p}");
    }
}

#[test]
fn finite_film_is_weaker_than_short() {
    let om = 300.0;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let spec = table1(72, 24, cav);
        let fb = FiniteBearing::direct(&spec).unwrap();
        let sb = short_of(&spec);
        for eps in [0.2, 0.5, 0.8] {
            let s = st(eps * spec.clearance, 0.0, 0.0, 0.0);
            let (a, b) = (fb.force(&s, om).unwrap(), sb.force(&s, om).unwrap());
            assert!(a[0].hypot(a[1]) < b[0].hypot(b[1]), "{cav:?} eps {eps}");
        }
    }
}

/// Half-Sommerfeld (Gumbel) infinitely long bearing, steady: radial force
/// 12 mu Omega R^3 L eps^2 / (c^2 (2 + eps^2)(1 - eps^2)) towards the centre, tangential
/// 6 pi mu Omega R^3 L eps / (c^2 (2 + eps^2) sqrt(1 - eps^2)) in the direction of rotation.
fn half_sommerfeld(spec: &FiniteBearingSpec, eps: f64, om: f64) -> (f64, f64) {
    let (mu, r, l, c) = (spec.viscosity, spec.radius, spec.length, spec.clearance);
    let k = mu * om * r.powi(3) * l / (c * c * (2.0 + eps * eps));
    (
        -12.0 * k * eps * eps / (1.0 - eps * eps),
        6.0 * PI * k * eps / (1.0 - eps * eps).sqrt(),
    )
}

#[test]
fn long_bearing_limit() {
    let om = 200.0;
    let eps = 0.6;
    let mut defs = Vec::new();
    let lds = [2.0, 4.0, 8.0];
    for &ld in &lds {
        let nz = (ld * 20.0) as usize;
        let spec = with_ld(ld, 144, nz, Cavitation::Gumbel);
        let fb = FiniteBearing::direct(&spec).unwrap();
        let c = spec.clearance;
        let s = st(eps * c, 0.0, 0.0, 0.0);
        let f = fb.force(&s, om).unwrap();
        let (fr, ft) = half_sommerfeld(&spec, eps, om);
        let d = rel(f, [fr, ft]);
        defs.push(d);
        if ld == 8.0 {
            // mid-plane pressure against the Sommerfeld pressure
            // (Sommerfeld; h = c (1 - eps cos T), the minimum film at T = 0):
            // p = -6 mu Omega (R/c)^2 eps sin T (2 - eps cos T) / ((2 + eps^2)(1 - eps cos T)^2)
            let p = fb.pressure_field(&s, om).unwrap();
            let (mut worst, mut pmax) = (0.0f64, 0.0f64);
            for (i, row) in p.iter().enumerate() {
                let t = i as f64 * 2.0 * PI / spec.n_theta as f64;
                let ex = -6.0
                    * spec.viscosity
                    * om
                    * (spec.radius / c).powi(2)
                    * eps
                    * t.sin()
                    * (2.0 - eps * t.cos())
                    / ((2.0 + eps * eps) * (1.0 - eps * t.cos()).powi(2));
                worst = worst.max((row[0] - ex.max(0.0)).abs());
                pmax = pmax.max(ex);
            }
            eprintln!(
                "long limit: mid-plane pressure at L/D = 8, max error / peak = {:.2e}",
                worst / pmax
            );
            assert!(worst < 2e-3 * pmax);
        }
    }
    let p = fit_exponent(&lds, &defs);
    eprintln!(
        "long limit: force deficit vs half-Sommerfeld {defs:?} at L/D {lds:?}, exponent {p:.3}"
    );
    assert!(defs[2] < 0.15 && defs[0] > defs[1] && defs[1] > defs[2]);
    assert!((p + 1.0).abs() < 0.3, "exponent {p}");
}

/// Raimondi & Boyd (1958), "A solution for the finite journal bearing and its application to
/// analysis and design", ASLE Trans. 1, parts I-III: full (360 deg) bearing, Reynolds
/// (Swift-Stieber) boundary condition; as reproduced in Shigley's Mechanical Engineering Design
/// (table of the Raimondi-Boyd chart data). Columns: eps, Sommerfeld number
/// S = (R/c)^2 mu N / P (N in rev/s, P = W / (L D)), attitude angle (deg).
/// (eps, S, attitude in deg)
type RbRow = (f64, f64, f64);

const RAIMONDI_BOYD: [(f64, [RbRow; 7]); 3] = [
    (
        1.0,
        [
            (0.1, 1.33, 79.5),
            (0.2, 0.631, 74.02),
            (0.4, 0.264, 63.10),
            (0.6, 0.121, 50.58),
            (0.8, 0.0446, 36.24),
            (0.9, 0.0188, 26.45),
            (0.97, 0.00474, 15.47),
        ],
    ),
    (
        0.5,
        [
            (0.1, 4.31, 81.62),
            (0.2, 2.03, 74.94),
            (0.4, 0.779, 61.45),
            (0.6, 0.319, 48.14),
            (0.8, 0.0923, 33.31),
            (0.9, 0.0313, 23.66),
            (0.97, 0.00609, 13.75),
        ],
    ),
    (
        0.25,
        [
            (0.1, 16.2, 82.31),
            (0.2, 7.57, 75.18),
            (0.4, 2.83, 60.86),
            (0.6, 1.07, 46.95),
            (0.8, 0.261, 29.42),
            (0.9, 0.0736, 19.71),
            (0.97, 0.0101, 11.0),
        ],
    ),
];

/// Sommerfeld number and attitude angle (deg) of the steady film at eccentricity ratio eps.
fn sommerfeld(b: &FiniteBearing, eps: f64, om: f64) -> (f64, f64) {
    let s = &b.spec;
    let f = b.force(&st(eps * s.clearance, 0.0, 0.0, 0.0), om).unwrap();
    let w = f[0].hypot(f[1]);
    let n = om / (2.0 * PI);
    let somm = (s.radius / s.clearance).powi(2) * s.viscosity * n * s.length * 2.0 * s.radius / w;
    // load W = -F; angle between the line of centres (+x) and the load line
    let att = (-f[1]).atan2(-f[0]).abs().to_degrees();
    (somm, att)
}

#[test]
fn raimondi_boyd_tables() {
    // Raimondi & Boyd hold p = 0 on the line of maximum film thickness (the oil inlet) and apply
    // the Reynolds condition at the film's trailing edge: here a zero-pressure axial groove one
    // grid line wide at the maximum film (T = pi for a journal displaced along +x).
    let om = 100.0;
    let nt = 144;
    let (mut ws, mut wa) = (0.0f64, 0.0f64);
    for (ld, rows) in RAIMONDI_BOYD {
        let mut spec = with_ld(ld, nt, 40, Cavitation::Reynolds);
        spec.grooves = vec![AxialGroove {
            angle: PI,
            width: 0.5 * 2.0 * PI / nt as f64,
        }];
        let b = FiniteBearing::direct(&spec).unwrap();
        // the plain complementarity film (no inlet line) carries the same load to a few percent
        let free = FiniteBearing::direct(&with_ld(ld, nt, 40, Cavitation::Reynolds)).unwrap();
        for (eps, s_ref, a_ref) in rows {
            let (s, a) = sommerfeld(&b, eps, om);
            let es = (s - s_ref).abs() / s_ref;
            let ea = (a - a_ref).abs();
            eprintln!("R&B L/D {ld} eps {eps}: S {s:.4} (ref {s_ref}, {:+.2} %), attitude {a:.2} deg (ref {a_ref}, {:+.2})", 100.0 * (s - s_ref) / s_ref, a - a_ref);
            assert!(es < 0.035, "L/D {ld} eps {eps}: S {s} vs {s_ref}");
            let tol = if ld >= 0.5 { 0.6 } else { 2.5 };
            assert!(ea < tol, "L/D {ld} eps {eps}: attitude {a} vs {a_ref}");
            ws = ws.max(es);
            wa = wa.max(ea);
            let (sf, _) = sommerfeld(&free, eps, om);
            assert!(
                (sf - s_ref).abs() < 0.035 * s_ref,
                "free film L/D {ld} eps {eps}: S {sf} vs {s_ref}"
            );
        }
    }
    eprintln!(
        "Raimondi & Boyd: worst S error {:.2} %, worst attitude error {wa:.2} deg",
        100.0 * ws
    );
}

#[test]
fn mesh_convergence_is_second_order() {
    let om = 300.0;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let base = table1(36, 8, cav);
        let c = base.clearance;
        let s = st(0.45 * c, -0.3 * c, 0.1 * c * om, 0.05 * c * om);
        let mut f = Vec::new();
        let mut h = Vec::new();
        for k in 0..4 {
            let m = 1 << k;
            let spec = table1(36 * m, 8 * m, cav);
            f.push(FiniteBearing::direct(&spec).unwrap().force(&s, om).unwrap());
            h.push(1.0 / m as f64);
        }
        let d: Vec<f64> = (0..3)
            .map(|k| (f[k][0] - f[k + 1][0]).hypot(f[k][1] - f[k + 1][1]))
            .collect();
        let orders: Vec<f64> = (0..2).map(|k| (d[k] / d[k + 1]).log2()).collect();
        let p = fit_exponent(&h[..3], &d);
        eprintln!("mesh convergence ({cav:?}): successive differences {d:?}, orders {orders:.3?}, fitted exponent {p:.3}");
        let tol = if cav == Cavitation::Gumbel { 0.2 } else { 0.35 };
        assert!((p - 2.0).abs() < tol, "{cav:?}: exponent {p}");
    }
}

#[test]
fn jacobian_matches_central_differences() {
    let om = 400.0;
    let mut specs = vec![
        table1(72, 24, Cavitation::Gumbel),
        table1(72, 24, Cavitation::Reynolds),
    ];
    let mut grooved = table1(72, 24, Cavitation::Reynolds);
    grooved.grooves = vec![
        AxialGroove {
            angle: PI / 2.0,
            width: 0.3,
        },
        AxialGroove {
            angle: -PI / 2.0,
            width: 0.3,
        },
    ];
    grooved.supply_pressure = 2e4;
    specs.push(grooved);
    let mut mr = table2_mr(1.0);
    mr.n_theta = 72;
    mr.n_z = 24;
    specs.push(mr);
    for spec in specs {
        let b = FiniteBearing::direct(&spec).unwrap();
        let c = spec.clearance;
        let mut worst = 0.0f64;
        for s in sample_states(c, om) {
            let err = fd_check(&b, &s, om, c * om);
            worst = worst.max(err);
        }
        eprintln!(
            "FD Jacobian ({:?}, grooves {}, MR {}): worst {worst:.2e}",
            spec.cavitation,
            spec.grooves.len(),
            spec.mr.is_some()
        );
        assert!(worst < 1e-5, "{worst}");
    }
}

/// The paper's Table 2 MR bearing (R = 33.35 mm, L = 100 mm, c = 10 um, mu_f = 0.09 Pa s,
/// N = 570 turns, A = 1e-10, mu_r = 5).
fn table2_mr(current: f64) -> FiniteBearingSpec {
    let mut s = FiniteBearingSpec::plain(0, 33.35e-3, 0.1, 10e-6, 0.09);
    s.cavitation = Cavitation::Gumbel;
    s.mr = Some(FiniteMrSpec::quadratic(
        current,
        570.0,
        20.0,
        1e-10,
        5.0 * 4e-7 * PI,
    ));
    s
}

#[test]
fn mr_at_zero_current_is_newtonian() {
    let om = 300.0;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut spec = table2_mr(0.0);
        spec.cavitation = cav;
        let mut plain = spec.clone();
        plain.mr = None;
        let (a, b) = (
            FiniteBearing::direct(&spec).unwrap(),
            FiniteBearing::direct(&plain).unwrap(),
        );
        for s in sample_states(spec.clearance, om) {
            assert_eq!(
                a.force_jacobian(&s, om).unwrap(),
                b.force_jacobian(&s, om).unwrap()
            );
        }
    }
}

#[test]
fn mr_short_limit_equals_mr_bearing() {
    // Gumbel MR film (with the pull) against the short MR bearing, L/D -> 0, at two speeds (the
    // yield switch moves inside the film at the lower one).
    for om in [500.0, 40.0] {
        let lds = [0.025, 0.05, 0.1];
        let mut worst = vec![0.0f64; lds.len()];
        for (k, &ld) in lds.iter().enumerate() {
            let mut spec = table2_mr(1.0);
            spec.length = ld * 2.0 * spec.radius;
            spec.n_theta = 1440;
            spec.n_z = 8;
            // film only: compare the films (the pull is the same function in both)
            if let Some(m) = spec.mr.as_mut() {
                m.permeability = 0.0;
            }
            let fb = FiniteBearing::direct(&spec).unwrap();
            let mb = MrBearing::new(&spec.mr_spec(spec.mr.as_ref().unwrap())).unwrap();
            for s in sample_states(spec.clearance, om) {
                let (a, b) = (fb.force(&s, om).unwrap(), mb.force(&s, om).unwrap());
                worst[k] = worst[k].max(rel(a, b));
            }
        }
        let p = fit_exponent(&lds, &worst);
        eprintln!("MR short limit at {om} rad/s: rel. diff {worst:?}, exponent {p:.3}");
        assert!(worst[0] < 0.005 && (p - 2.0).abs() < 0.15, "{worst:?} {p}");
    }
    // The pull is added as in the short MR bearing.
    let spec = table2_mr(1.0);
    let fb = FiniteBearing::direct(&spec).unwrap();
    let mut film = spec.clone();
    film.mr.as_mut().unwrap().permeability = 0.0;
    let ff = FiniteBearing::direct(&film).unwrap();
    let mb = MrBearing::new(&spec.mr_spec(spec.mr.as_ref().unwrap())).unwrap();
    let s = st(3e-6, -2e-6, 1e-3, 0.0);
    let (a, b) = (
        fb.force_jacobian(&s, 300.0).unwrap(),
        ff.force_jacobian(&s, 300.0).unwrap(),
    );
    let p = mb.magnetic_pull(s.x, s.y);
    for i in 0..2 {
        assert!((a.force[i] - b.force[i] - p.force[i]).abs() <= 1e-9 * a.force[i].abs().max(1.0));
        for j in 0..4 {
            assert!(
                (a.jac[i][j] - b.jac[i][j] - p.jac[i][j]).abs()
                    <= 1e-9 * a.jac[i][j].abs().max(1.0)
            );
        }
    }
}

/// A scheduled coil current reaches the film: the force and Jacobian at an operating current
/// equal, bit for bit, those of the same bearing built with that nominal current (yield zone,
/// viscosity and pull of that current), for both cavitation models; a film tabulated at its
/// nominal 0 A leaves its table at any other current; a non-finite current is refused.
#[test]
fn operating_current_reaches_the_film() {
    let om = 300.0;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let at = |current: f64, table: TableChoice| {
            let mut spec = table2_mr(current);
            spec.cavitation = cav;
            spec.n_theta = 36;
            spec.n_z = 8;
            spec.table = table;
            FiniteBearing::with_cache(&spec, &Cache::Off).unwrap()
        };
        let (nominal, other) = (at(1.0, TableChoice::Off), at(0.4, TableChoice::Off));
        assert!(nominal.is_current_driven() && nominal.nominal_current() == 1.0);
        let tabulated = at(
            0.0,
            TableChoice::Table(TableSpec {
                eccentricity_points: 12,
                angle_points: 16,
                max_eccentricity: 0.9,
            }),
        );
        assert!(tabulated.table().is_some());
        for s in sample_states(nominal.spec.clearance, om) {
            let op = |current| Operating { speed: om, current };
            let want = other.force_jacobian(&s, om).unwrap();
            assert_eq!(nominal.force_jacobian_at(&s, op(0.4)).unwrap(), want);
            assert_eq!(
                nominal.force_jacobian_at(&s, op(1.0)).unwrap(),
                nominal.force_jacobian(&s, om).unwrap()
            );
            assert!(
                rel(want.force, nominal.force(&s, om).unwrap()) > 0.05,
                "{cav:?}: the current changes the force"
            );
            // the table holds 0 A only
            assert_eq!(
                tabulated.force_jacobian_at(&s, op(0.0)).unwrap(),
                tabulated.force_jacobian(&s, om).unwrap()
            );
            assert_eq!(
                tabulated.force_jacobian_at(&s, op(1.0)).unwrap(),
                nominal.force_jacobian(&s, om).unwrap()
            );
        }
        let s = st(0.3 * nominal.spec.clearance, 0.0, 0.0, 0.0);
        for bad in [f64::NAN, f64::INFINITY] {
            let r = nominal.force_jacobian_at(
                &s,
                Operating {
                    speed: om,
                    current: bad,
                },
            );
            assert!(
                matches!(r, Err(Error::InvalidModel { ref field, .. }) if field == "current"),
                "{r:?}"
            );
        }
    }
    // a Newtonian film has no coil
    let plain = FiniteBearing::direct(&table1(36, 8, Cavitation::Gumbel)).unwrap();
    assert!(!plain.is_current_driven() && plain.nominal_current() == 0.0);
}

#[test]
fn groove_pressure_pushes_the_centred_journal_away() {
    let mut spec = table1(72, 24, Cavitation::Reynolds);
    let ang = 8.0 * 2.0 * PI / 72.0; // on a grid line: the groove is symmetric about it
    spec.grooves = vec![AxialGroove {
        angle: ang,
        width: 0.4,
    }];
    spec.supply_pressure = 1e5;
    let b = FiniteBearing::direct(&spec).unwrap();
    let f = b.force(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
    let m = f[0].hypot(f[1]);
    assert!(m > 0.0);
    assert!(
        (f[0] / m + ang.cos()).abs() < 1e-9 && (f[1] / m + ang.sin()).abs() < 1e-9,
        "{f:?}"
    );
    // The groove's own area times the supply pressure bounds the force from below.
    assert!(m > 1e5 * 0.4 * spec.radius * spec.length * 0.5);
    let p = b.pressure_field(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
    assert!((p[10][0] - 1e5).abs() < 1e-6, "{}", p[10][0]);
}

#[test]
fn zero_film_state() {
    // At rest without rotation: zero force, finite Jacobian (half the full-film damping).
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let b = FiniteBearing::direct(&table1(72, 24, cav)).unwrap();
        let fj = b.force_jacobian(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
        assert_eq!(fj.force, [0.0, 0.0]);
        assert!(fj.jac[0][2] < 0.0 && fj.jac[1][3] < 0.0);
        assert!((fj.jac[0][2] - fj.jac[1][3]).abs() < 1e-9 * fj.jac[0][2].abs());
        // compare with the average of the squeeze damping over directions at a tiny velocity
        let c = b.spec.clearance;
        let v = 1e-9 * c;
        let mut avg = 0.0;
        let n = 16;
        for k in 0..n {
            let t = 2.0 * PI * (k as f64 + 0.5) / n as f64;
            let g = b
                .force_jacobian(&st(0.0, 0.0, v * t.cos(), v * t.sin()), 0.0)
                .unwrap();
            avg += 0.5 * (g.jac[0][2] + g.jac[1][3]) / n as f64;
        }
        eprintln!(
            "{cav:?}: degenerate damping {} vs direction average {avg}",
            fj.jac[0][2]
        );
        assert!((fj.jac[0][2] - avg).abs() < 0.1 * avg.abs());
    }
}

#[test]
fn bad_input_errors() {
    let b = FiniteBearing::direct(&table1(72, 24, Cavitation::Reynolds)).unwrap();
    let c = b.spec.clearance;
    for s in [
        st(f64::NAN, 0.0, 0.0, 0.0),
        st(0.0, f64::INFINITY, 0.0, 0.0),
        st(0.0, 0.0, f64::NAN, 0.0),
    ] {
        assert!(matches!(b.force(&s, 10.0), Err(Error::InvalidState { .. })));
    }
    assert!(matches!(
        b.force(&st(0.0, 0.0, 0.0, 0.0), f64::NAN),
        Err(Error::InvalidState { .. })
    ));
    assert!(matches!(
        b.force(&st(0.6 * c, 0.8 * c, 0.0, 0.0), 10.0),
        Err(Error::Contact { .. })
    ));
    assert!(matches!(
        b.force(&st(2.0 * c, 0.0, 0.0, 0.0), 10.0),
        Err(Error::Contact { .. })
    ));
    // very close to the wall: finite
    let fj = b
        .force_jacobian(&st((1.0 - 1e-9) * c, 0.0, 0.0, 0.0), 100.0)
        .unwrap();
    assert_finite(&fj);
    let mut s = table1(72, 24, Cavitation::Reynolds);
    s.n_theta = 4;
    assert!(
        matches!(FiniteBearing::new(&s), Err(Error::InvalidModel { field, .. }) if field == "n_theta")
    );
    s = table1(72, 24, Cavitation::Reynolds);
    s.length = 0.0;
    assert!(
        matches!(FiniteBearing::new(&s), Err(Error::InvalidModel { field, .. }) if field == "length")
    );
}

fn table_spec() -> TableSpec {
    TableSpec {
        eccentricity_points: 24,
        angle_points: 48,
        max_eccentricity: 0.9,
    }
}

#[test]
fn table_matches_direct_solve_and_is_consistent() {
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut spec = table1(48, 12, cav);
        spec.table = TableChoice::Table(table_spec());
        let tb = FiniteBearing::with_cache(&spec, &Cache::Off).unwrap();
        let db = FiniteBearing::direct(&spec).unwrap();
        let c = spec.clearance;
        let om = 250.0;
        let (mut wf, mut wj, mut wc) = (0.0f64, 0.0f64, 0.0f64);
        for p in crate::bearing::short::tests::lcg_states(60, 31) {
            let (eps, th, vx, vy, _) = p;
            let eps = eps * 0.9 / 0.95;
            let s = st(
                eps * c * th.cos(),
                eps * c * th.sin(),
                0.3 * vx * c * om,
                0.3 * vy * c * om,
            );
            let (a, b) = (
                tb.force_jacobian(&s, om).unwrap(),
                db.force_jacobian(&s, om).unwrap(),
            );
            wf = wf.max(rel(a.force, b.force));
            wj = wj.max(jac_err(&a.jac, &b.jac));
            // the interpolant's Jacobian is the derivative of the interpolant
            wc = wc.max(fd_check(&tb, &s, om, c * om));
        }
        eprintln!("table ({cav:?}, 24 x 48 nodes, 48 x 12 grid): force {wf:.2e}, Jacobian {wj:.2e}, self-consistency {wc:.2e}");
        let (tf, tj) = if cav == Cavitation::Gumbel {
            (3e-3, 3e-2)
        } else {
            (3e-2, 0.15)
        };
        assert!(wf < tf && wj < tj && wc < 1e-6, "{wf} {wj} {wc}");
        // outside the table: the direct solve
        let s = st(0.93 * c, 0.0, 0.0, 0.0);
        assert_eq!(
            tb.force_jacobian(&s, om).unwrap(),
            db.force_jacobian(&s, om).unwrap()
        );
    }
}

#[test]
fn table_cache_round_trip_and_damage() {
    let dir = std::env::temp_dir().join(format!("mrrotor-finite-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut spec = table1(32, 8, Cavitation::Gumbel);
    spec.table = TableChoice::Table(TableSpec {
        eccentricity_points: 10,
        angle_points: 16,
        max_eccentricity: 0.8,
    });
    // the folder alone (cache::table adds the memory, which would answer the later calls)
    let (bearing, ts) = (
        FiniteBearing::direct(&spec).unwrap(),
        spec.table_spec().unwrap(),
    );
    let load = || cache::load_or_build(&bearing, &ts, Some(&dir)).unwrap();
    let a = load();
    let key = a.key;
    let file = cache::table_path(&dir, key);
    let bytes = std::fs::read(&file).unwrap();
    let before = cache::cache_stats();
    let b = load();
    assert_eq!(a, b);
    assert_eq!(cache::cache_stats().loaded, before.loaded + 1);
    // damage one byte of the payload: detected (checksum) and rebuilt
    let mut bad = bytes.clone();
    bad[100] ^= 0x40;
    std::fs::write(&file, &bad).unwrap();
    let c = load();
    assert_eq!(a, c);
    assert_eq!(std::fs::read(&file).unwrap(), bytes);
    // truncated and garbage files
    for junk in [
        &bytes[..bytes.len() / 2],
        b"not a table".as_slice(),
        &[][..],
    ] {
        std::fs::write(&file, junk).unwrap();
        let d = load();
        assert_eq!(a, d);
        assert_eq!(std::fs::read(&file).unwrap(), bytes);
    }
    // a bearing through the cache gets the same table, and a second one its copy in memory
    let cached = Cache::Dir(dir.clone());
    let e = FiniteBearing::with_cache(&spec, &cached).unwrap();
    let hits = cache::cache_stats().memory;
    let f = FiniteBearing::with_cache(&spec, &cached).unwrap();
    assert_eq!(e.table(), Some(&a));
    assert!(std::ptr::eq(e.table().unwrap(), f.table().unwrap()));
    assert!(cache::cache_stats().memory > hits);
    // another geometry (L/D) has another key; the same L/D with another radius shares it
    let mut other = spec.clone();
    other.length *= 1.1;
    assert_ne!(
        table::table_key(
            &FiniteBearing::direct(&other).unwrap(),
            &other.table_spec().unwrap()
        ),
        key
    );
    let mut scaled = spec.clone();
    scaled.radius *= 2.0;
    scaled.length *= 2.0;
    scaled.clearance *= 3.0;
    assert_eq!(
        table::table_key(
            &FiniteBearing::direct(&scaled).unwrap(),
            &scaled.table_spec().unwrap()
        ),
        key
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The finite film's solvers (the separable full-film solve, the banded Cholesky of the
/// active-set iterations, the adjoint solves) in their AVX2 + FMA builds give the bits of their
/// baseline builds: Gumbel, Reynolds, a grooved Reynolds and an MR film, each from a fresh
/// workspace (no warm start from the other run).
#[test]
fn avx2_builds_of_the_film_solvers_are_the_portable_builds() {
    if !crate::simd::has_avx2_fma() {
        eprintln!("no AVX2 + FMA on this CPU: both runs take the portable build");
    }
    let mut grooved = table1(48, 12, Cavitation::Reynolds);
    grooved.grooves = vec![AxialGroove {
        angle: 0.3,
        width: 0.3,
    }];
    grooved.supply_pressure = 3e3;
    let mut mr = table1(32, 8, Cavitation::Reynolds);
    mr.mr = Some(FiniteMrSpec::quadratic(1.0, 300.0, 20.0, 1e-10, 0.0));
    let films = [
        table1(48, 12, Cavitation::Gumbel),
        table1(48, 12, Cavitation::Reynolds),
        grooved,
        mr,
    ];
    let raw_bits = |r: &reynolds::Raw| -> Vec<u64> {
        r.phi
            .iter()
            .chain(&r.d_x)
            .chain(&r.d_y)
            .chain(&r.d_a)
            .chain(&r.d_b)
            .map(|v| v.to_bits())
            .collect()
    };
    for spec in &films {
        let b = FiniteBearing::direct(spec).unwrap();
        for (eps, th, a, bb, om) in crate::bearing::short::tests::lcg_states(12, 5) {
            let (xx, yy) = (eps * th.cos(), eps * th.sin());
            let solve = || {
                let pb = b.problem(om, spec.clearance * eps);
                let mut p = Vec::new();
                let r = reynolds::solve(
                    &pb,
                    xx,
                    yy,
                    a,
                    bb,
                    &mut reynolds::Workspace::default(),
                    Some(&mut p),
                )
                .unwrap();
                (
                    raw_bits(&r),
                    r.steps,
                    p.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                )
            };
            let fast = solve();
            let base = crate::simd::portable(solve);
            assert_eq!(
                fast, base,
                "{:?} at ({xx}, {yy}, {a}, {bb})",
                spec.cavitation
            );
        }
    }
}

/// K P - r on every node of the grid, by the face fluxes (P of the end lines zero).
fn film_residual(g: &grid::Grid, coef: &[f64], p: &[f64], a: f64, b: f64) -> Vec<f64> {
    let mut w: Vec<f64> = (0..g.n).map(|k| -(a * g.rc[k] + b * g.rs[k])).collect();
    for f in &g.faces {
        let c = coef[f.ci as usize] * f.geo;
        let pb = if f.b == grid::END {
            0.0
        } else {
            p[f.b as usize]
        };
        w[f.a as usize] += c * (p[f.a as usize] - pb);
        if f.b != grid::END {
            w[f.b as usize] += c * (pb - p[f.a as usize]);
        }
    }
    w
}

/// Reduced solve of a plain bearing at (X, Y, A, B) in workspace `ws`, with its pressure.
fn reduced(
    b: &FiniteBearing,
    xx: f64,
    yy: f64,
    a: f64,
    bb: f64,
    ws: &mut reynolds::Workspace,
) -> (reynolds::Raw, Vec<f64>) {
    let pb = b.problem(0.0, b.spec.clearance * xx.hypot(yy));
    let mut p = Vec::new();
    let r = reynolds::solve(&pb, xx, yy, a, bb, ws, Some(&mut p)).unwrap();
    (r, p)
}

fn raw_close(r: &reynolds::Raw, q: &reynolds::Raw, tol: f64) -> bool {
    let pairs = [
        (r.phi, q.phi),
        (r.d_x, q.d_x),
        (r.d_y, q.d_y),
        (r.d_a, q.d_a),
        (r.d_b, q.d_b),
    ];
    pairs
        .iter()
        .all(|(u, v)| (u[0] - v[0]).hypot(u[1] - v[1]) <= tol * v[0].hypot(v[1]).max(1e-300))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The Reynolds film is the solution of the complementarity problem, checked on the
    /// residual of the whole (uncut, unreduced) system: P >= 0, K P - r >= 0, and
    /// P (K P - r) = 0, whatever the start of the active-set iteration (cold, warm from a near
    /// state, warm from an unrelated state); the warm results equal the cold one to rounding.
    #[test]
    fn reynolds_film_is_the_complementarity_solution(eps in 0.02..0.95f64, th in -PI..PI, ga in -PI..PI,
                                                     eps0 in 0.0..0.95f64, th0 in -PI..PI, ga0 in -PI..PI,
                                                     grooved in proptest::bool::ANY) {
        let mut spec = table1(48, 12, Cavitation::Reynolds);
        if grooved {
            spec.grooves = vec![AxialGroove { angle: 0.3, width: 0.3 }];
            spec.supply_pressure = 3e3;
        }
        let b = FiniteBearing::direct(&spec).unwrap();
        let (xx, yy, a, bb) = (eps * th.cos(), eps * th.sin(), ga.cos(), ga.sin());
        let mut cold_ws = reynolds::Workspace::default();
        let (cold, p) = reduced(&b, xx, yy, a, bb, &mut cold_ws);
        let g = &b.grid;
        let coef: Vec<f64> = g.cs.iter().map(|&(c, s)| (1.0 - xx * c - yy * s).powi(3)).collect();
        let w = film_residual(g, &coef, &p, a, bb);
        let pmax = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let wmax = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let fixed: Vec<usize> = b.fixed_lines.iter().flat_map(|&i| (0..g.nzh).map(move |j| g.idx(i, j))).collect();
        for k in 0..g.n {
            if fixed.contains(&k) {
                continue;
            }
            prop_assert!(p[k] >= 0.0, "P[{k}] = {:e}", p[k]);
            prop_assert!(w[k] >= -1e-10 * wmax, "w[{k}] = {:e}", w[k]);
            prop_assert!((p[k] * w[k]).abs() <= 1e-10 * pmax * wmax, "P w [{k}] = {:e}", p[k] * w[k]);
        }
        // warm from a nearby state (a time step of a whirl) and from an unrelated one
        for (x0, y0, a0, b0) in [(xx * 1.01, yy * 0.99, (ga + 0.01).cos(), (ga + 0.01).sin()),
                                 (eps0 * th0.cos(), eps0 * th0.sin(), ga0.cos(), ga0.sin())] {
            let mut ws = reynolds::Workspace::default();
            let _ = reduced(&b, x0, y0, a0, b0, &mut ws);
            let (warm, pw) = reduced(&b, xx, yy, a, bb, &mut ws);
            prop_assert!(raw_close(&warm, &cold, 1e-9), "warm {warm:?} cold {cold:?}");
            let dp = p.iter().zip(&pw).fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
            prop_assert!(dp <= 1e-11 * pmax, "pressure difference {dp:e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Rotating the journal state rotates the force: exactly (to rounding) for rotations by a
    /// multiple of the grid spacing, to the discretization error for any angle.
    #[test]
    fn rotational_invariance(eps in 0.0..0.9f64, th in -PI..PI, vx in -1.0..1.0f64, vy in -1.0..1.0f64,
                             k in 0usize..48, frac in 0.0..1.0f64, reynolds in proptest::bool::ANY) {
        let cav = if reynolds { Cavitation::Reynolds } else { Cavitation::Gumbel };
        let spec = table1(48, 12, cav);
        let b = FiniteBearing::direct(&spec).unwrap();
        let c = spec.clearance;
        let om = 300.0;
        let s = st(eps * c * th.cos(), eps * c * th.sin(), vx * c * om, vy * c * om);
        let f = b.force(&s, om).unwrap();
        let scale = f[0].hypot(f[1]);
        prop_assume!(scale > 0.0);
        for (rot, tol) in [(k as f64 * 2.0 * PI / 48.0, 1e-10), ((k as f64 + frac) * 2.0 * PI / 48.0, 0.05)] {
            let (cr, sr) = (rot.cos(), rot.sin());
            let r = |x: f64, y: f64| (cr * x - sr * y, sr * x + cr * y);
            let (x, y) = r(s.x, s.y);
            let (vx2, vy2) = r(s.vx, s.vy);
            let g = b.force(&st(x, y, vx2, vy2), om).unwrap();
            let (fx, fy) = r(f[0], f[1]);
            prop_assert!((fx - g[0]).hypot(fy - g[1]) <= tol * scale, "rot {rot}: {:e}", (fx - g[0]).hypot(fy - g[1]) / scale);
        }
    }
}

/// Figures for the results page (run with `cargo test --release -p mrrotor-core --lib
/// finite::tests::report -- --ignored --nocapture`): the table's error against the direct
/// solve on the default grid and table, and the finite / short ratios of the paper's bearings.
#[test]
#[ignore]
fn report_figures() {
    let om = 300.0;
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let mut spec = table1(72, 24, cav);
        spec.table = TableChoice::Table(TableSpec::default());
        let t0 = std::time::Instant::now();
        let tb = FiniteBearing::with_cache(&spec, &Cache::Off).unwrap();
        eprintln!(
            "{cav:?}: default table on the 72 x 24 grid built in {:.2} s",
            t0.elapsed().as_secs_f64()
        );
        let db = FiniteBearing::direct(&spec).unwrap();
        let c = spec.clearance;
        let bins = [(0.0, 0.3), (0.3, 0.6), (0.6, 0.8), (0.8, 0.9), (0.9, 0.95)];
        let ratios = [0.0, 0.1, 0.5, 2.0];
        eprintln!("  worst force / Jacobian error, rows eps, columns |v| / (c Omega) = {ratios:?}");
        let mut u = uniform(99);
        for (lo, hi) in bins {
            let mut row = String::new();
            for &q in &ratios {
                let (mut wf, mut wj) = (0.0f64, 0.0f64);
                for _ in 0..60 {
                    let eps = lo + (hi - lo) * u();
                    let th = 2.0 * PI * u();
                    let tv = 2.0 * PI * u();
                    let v = q * c * om;
                    let s = st(
                        eps * c * th.cos(),
                        eps * c * th.sin(),
                        v * tv.cos(),
                        v * tv.sin(),
                    );
                    let (a, b) = (
                        tb.force_jacobian(&s, om).unwrap(),
                        db.force_jacobian(&s, om).unwrap(),
                    );
                    wf = wf.max(rel(a.force, b.force));
                    wj = wj.max(jac_err(&a.jac, &b.jac));
                }
                row += &format!("  {wf:.1e} / {wj:.1e}");
            }
            eprintln!("  eps {lo:.2}-{hi:.2}:{row}");
        }
    }
    // finite / short ratios (film only), Table 1 and Table 2 bearings, 144 x 48 grid
    let ratio_row = |fb: &dyn Bearing, sb: &dyn Bearing, c: f64, om: f64| {
        [0.2, 0.5, 0.8]
            .iter()
            .map(|&eps| {
                let s = st(eps * c, 0.0, 0.0, 0.0);
                let (a, b) = (
                    fb.force_jacobian(&s, om).unwrap(),
                    sb.force_jacobian(&s, om).unwrap(),
                );
                let w = a.force[0].hypot(a.force[1]) / b.force[0].hypot(b.force[1]);
                format!(
                    "eps {eps}: W {w:.3}, kxx {:.3}, kyy {:.3}",
                    a.jac[0][0] / b.jac[0][0],
                    a.jac[1][1] / b.jac[1][1]
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
        let spec = table1(144, 48, cav);
        let fb = FiniteBearing::direct(&spec).unwrap();
        eprintln!(
            "Table 1 bearing (L/D 0.609), {cav:?} / short: {}",
            ratio_row(&fb, &short_of(&spec), spec.clearance, 300.0)
        );
    }
    for current in [0.0, 1.0] {
        for cav in [Cavitation::Gumbel, Cavitation::Reynolds] {
            let mut spec = table2_mr(current);
            spec.cavitation = cav;
            spec.n_theta = 144;
            spec.n_z = 48;
            spec.mr.as_mut().unwrap().permeability = 0.0;
            let fb = FiniteBearing::direct(&spec).unwrap();
            let mb = MrBearing::new(&spec.mr_spec(spec.mr.as_ref().unwrap())).unwrap();
            eprintln!("Table 2 MR bearing (L/D 1.5), I = {current} A, 500 rad/s, {cav:?} / short MR (film only): {}", ratio_row(&fb, &mb, spec.clearance, 500.0));
        }
    }
}

/// Timing of direct solves along a slowly moving state, two bearings evaluated in turn as in a
/// rotor's time loop (run with `cargo test --release -p mrrotor-core --lib
/// finite::tests::profile_direct -- --ignored --nocapture`; also the callgrind driver).
#[test]
#[ignore]
fn profile_direct() {
    let n: usize = std::env::var("MRROTOR_PROFILE_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    let cases: Vec<(&str, FiniteBearingSpec, f64, f64)> = vec![
        (
            "table 1, reynolds, eps 0.5",
            table1(72, 24, Cavitation::Reynolds),
            0.5,
            500.0,
        ),
        (
            "table 1, gumbel, eps 0.5",
            table1(72, 24, Cavitation::Gumbel),
            0.5,
            500.0,
        ),
        (
            "table 2 MR 1 A, reynolds, eps 2e-4",
            {
                let mut s = table2_mr(1.0);
                s.cavitation = Cavitation::Reynolds;
                s.mr.as_mut().unwrap().permeability = 0.0;
                s
            },
            2e-4,
            84.0,
        ),
    ];
    for (label, spec, eps, om) in cases {
        let bearings = [
            FiniteBearing::direct(&spec).unwrap(),
            FiniteBearing::direct(&spec).unwrap(),
        ];
        let c = spec.clearance;
        let t0 = std::time::Instant::now();
        let mut steps = 0;
        for k in 0..n {
            // a whirl orbit of 1 % of the eccentricity, 256 evaluations per turn
            let ph = k as f64 * 2.0 * PI / 256.0;
            let (x, y) = (
                eps * c * (1.0 + 0.01 * ph.cos()),
                -eps * c * (0.3 + 0.01 * ph.sin()),
            );
            let s = st(
                x,
                y,
                -0.01 * eps * c * om * ph.sin(),
                -0.01 * eps * c * om * ph.cos(),
            );
            let b = &bearings[k % 2];
            let pb = b.problem(om, c * (s.x / c).hypot(s.y / c));
            let (a, bb) = squeeze_wedge(&s, om);
            let r = reynolds::with_workspace(|ws| {
                reynolds::solve(&pb, s.x / c, s.y / c, a, bb, ws, None)
            })
            .unwrap();
            steps += r.steps;
        }
        let us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
        eprintln!(
            "{label}: {us:.0} us per force + Jacobian, {:.2} active-set steps",
            steps as f64 / n as f64
        );
    }
}
