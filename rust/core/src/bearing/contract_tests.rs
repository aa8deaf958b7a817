//! The contract of every force law, Jacobian and table lookup: for any finite state inside the
//! clearance, with random valid parameters, no panic and no non-finite number. An evaluation
//! may refuse a state (an error: contact, a force beyond the floating-point range right at the
//! wall), but inside e/c <= 0.99 at ordinary speeds and velocities it must succeed.
//!
//! The laws are built from model-file JSON (the way a user's model reaches them) with their
//! parameters drawn over the ranges of real machines and beyond: short, MR (local field or a
//! saturating magnetic circuit), squeeze-film dampers (Newtonian and MR, every seal), finite
//! films (direct, through a force table, MR), linear and tabulated bearings; and the lanes that
//! evaluate short and tabulated finite bearings four at a time.

use proptest::prelude::*;

use super::batch::LaneKernel;
use super::finite::batch::TableBatch;
use super::finite::{Cache, FiniteBearing};
use super::lanes::LANES;
use super::short::{ShortBatch, ShortBearing};
use super::{Bearing, ForceJacobian, JournalState, Operating};
use crate::model::BearingSpec;

/// `lo (hi / lo)^u`: a value spread over decades.
fn log(lo: f64, hi: f64, u: f64) -> f64 {
    lo * (hi / lo).powf(u)
}

fn pick<T: Copy>(options: &[T], u: f64) -> T {
    options[((u * options.len() as f64) as usize).min(options.len() - 1)]
}

/// A film geometry: radius 5-200 mm, L/D 0.1-2, clearance 2e-4 to 5e-3 of the radius,
/// viscosity 1 mPa s to 1 Pa s.
fn geometry(p: &[f64]) -> serde_json::Value {
    let r = log(5e-3, 0.2, p[0]);
    serde_json::json!({
        "node": 0,
        "radius": r,
        "length": 2.0 * r * log(0.1, 2.0, p[1]),
        "clearance": r * log(2e-4, 5e-3, p[2]),
        "viscosity": log(1e-3, 1.0, p[3]),
    })
}

fn merge(mut a: serde_json::Value, b: serde_json::Value) -> serde_json::Value {
    for (k, v) in b.as_object().expect("an object") {
        a[k] = v.clone();
    }
    a
}

/// The yield law fields of an MR fluid (quadratic, power or saturating).
fn yield_law(p: &[f64]) -> serde_json::Value {
    match pick(&["quadratic", "power", "saturating"], p[0]) {
        "quadratic" => {
            serde_json::json!({"yield_law": "quadratic", "yield_coefficient": log(1e-12, 1e-6, p[1])})
        }
        "power" => {
            serde_json::json!({"yield_law": "power", "yield_coefficient": log(1e-6, 1.0, p[1]), "yield_exponent": 1.0 + 1.5 * p[2]})
        }
        _ => {
            serde_json::json!({"yield_law": "saturating", "yield_coefficient": log(1e-8, 1e-4, p[1]), "yield_saturation": log(1e3, 1e5, p[2])})
        }
    }
}

/// A magnetic circuit with saturating iron and fluid, its two pole faces within the film
/// length `length` (m).
fn circuit(p: &[f64], length: f64) -> serde_json::Value {
    serde_json::json!({
        "gaps": 2,
        "pole_length": length * (0.05 + 0.4 * p[0]),
        "iron_length": log(1e-2, 0.3, p[1]),
        "iron_area_ratio": log(0.2, 2.0, p[2]),
        "iron": {"curve": "froehlich_kennelly", "relative_permeability": log(100.0, 5000.0, p[3]), "saturation_polarization": 1.0 + p[4]},
        "fluid": {"curve": "froehlich_kennelly", "relative_permeability": 1.5 + 8.0 * p[5], "saturation_polarization": 0.3 + p[6]},
    })
}

/// Which law, from the first parameter: 0 short, 1 MR, 2 MR with a circuit, 3 damper, 4 MR
/// damper, 5 finite direct, 6 finite table, 7 finite MR, 8 linear, 9 tabulated.
const KINDS: usize = 10;

/// A random valid bearing spec of `kind`, from unit parameters `p`.
fn spec(kind: usize, p: &[f64; 24]) -> BearingSpec {
    let g = geometry(&p[..4]);
    let json = match kind {
        0 => merge(g, serde_json::json!({"kind": "short"})),
        1 | 2 => {
            let mut m = merge(
                merge(g, yield_law(&p[4..7])),
                serde_json::json!({
                    "kind": "mr",
                    "current": 5.0 * p[7],
                    "turns": log(1.0, 1000.0, p[8]),
                    "plastic_viscosity_ratio": 1.0 + 49.0 * p[9],
                    "permeability": 2e-6 * p[10],
                    "mmf": pick(&["half_turns", "full_turns"], p[11]),
                }),
            );
            if kind == 2 {
                m["circuit"] = circuit(&p[12..19], m["length"].as_f64().unwrap());
            }
            m
        }
        3 | 4 => {
            let seal = match pick(&[0, 1, 2], p[4]) {
                0 => serde_json::json!({"seal": "open"}),
                1 => serde_json::json!({"seal": "sealed"}),
                _ => {
                    serde_json::json!({"seal": "clearance", "gap": g["clearance"].as_f64().unwrap() * log(0.05, 1.0, p[5]), "length": 0.005})
                }
            };
            let mut d = merge(
                g,
                serde_json::json!({
                    "kind": "squeeze_film_damper",
                    "cavitation": pick(&["pi_film", "full_film"], p[6]),
                    "end_seal": seal,
                    "centring_spring": {"stiffness": log(1e3, 1e8, p[7]), "damping": 1e3 * p[8], "preload_y": 100.0 * p[9]},
                }),
            );
            if kind == 4 {
                let mut fluid = merge(
                    yield_law(&p[10..13]),
                    serde_json::json!({"turns": log(1.0, 500.0, p[13]), "current": 3.0 * p[14], "plastic_viscosity_ratio": 1.0 + 30.0 * p[15], "magnetic_pull": p[16] < 0.5}),
                );
                fluid["circuit"] = circuit(&p[17..24], d["length"].as_f64().unwrap());
                d["mr"] = fluid;
            }
            d
        }
        5..=7 => {
            // small grids: every state solves the film (or builds a table) in a debug build
            let mut f = merge(
                g,
                serde_json::json!({
                    "kind": "finite",
                    "n_theta": pick(&[16, 20, 24], p[4]),
                    "n_z": pick(&[4, 6, 8], p[5]),
                    "cavitation": pick(&["reynolds", "gumbel"], p[6]),
                    "table": "off",
                }),
            );
            if kind == 6 {
                f["table"] = serde_json::json!({"eccentricity_points": 8 + (4.0 * p[7]) as usize, "angle_points": 8 + (8.0 * p[8]) as usize, "max_eccentricity": 0.8 + 0.19 * p[9]});
            }
            if kind == 7 {
                f["mr"] = merge(
                    yield_law(&p[10..13]),
                    serde_json::json!({"current": 5.0 * p[13], "turns": log(1.0, 1000.0, p[14]), "plastic_viscosity_ratio": 1.0 + 49.0 * p[15], "permeability": 2e-6 * p[16]}),
                );
            }
            f
        }
        8 => serde_json::json!({
            "kind": "linear", "node": 0,
            "kxx": log(1e3, 1e10, p[0]), "kxy": log(1e3, 1e10, p[1]) * (p[2] - 0.5), "kyx": -log(1e3, 1e10, p[1]) * (p[3] - 0.5),
            "kyy": log(1e3, 1e10, p[4]), "cxx": log(1.0, 1e6, p[5]), "cyy": log(1.0, 1e6, p[6]), "mxx": p[7],
        }),
        _ => {
            let speeds = [0.0, 100.0 + 900.0 * p[0], 2000.0 + 8000.0 * p[1]];
            serde_json::json!({
                "kind": "tabulated", "node": 0, "speeds": speeds,
                "kxx": [log(1e5, 1e9, p[2]), log(1e5, 1e9, p[3]), log(1e5, 1e9, p[4])],
                "kxy": [0.0, log(1e4, 1e8, p[5]), -log(1e4, 1e8, p[6])],
                "kyy": log(1e5, 1e9, p[7]),
                "cxx": [log(10.0, 1e5, p[8]), log(10.0, 1e5, p[9]), log(10.0, 1e5, p[10])],
                "cyy": log(10.0, 1e5, p[11]),
                "interpolation": pick(&["pchip", "linear"], p[12]),
                "extrapolation": pick(&["linear", "clamp"], p[13]),
            })
        }
    };
    let spec: BearingSpec =
        serde_json::from_value(json.clone()).unwrap_or_else(|e| panic!("{json}: {e}"));
    spec.validate("").unwrap_or_else(|e| panic!("{json}: {e}"));
    spec
}

/// The force law of a spec (a finite bearing's table built here, not in the user's cache).
fn law(spec: &BearingSpec) -> Box<dyn Bearing> {
    match spec {
        BearingSpec::Linear(l) => Box::new(*l),
        BearingSpec::Finite(f) => Box::new(FiniteBearing::with_cache(f, &Cache::Off).unwrap()),
        s => super::build(s).unwrap().expect("a nonlinear law"),
    }
}

/// The length and speed scales of a law's states: its clearance (1 mm for linear bearings).
fn scale(b: &dyn Bearing) -> f64 {
    let c = b.clearance();
    if c.is_finite() && c > 0.0 {
        c
    } else {
        1e-3
    }
}

fn finite(fj: &ForceJacobian) -> bool {
    fj.force
        .iter()
        .chain(fj.jac.iter().flatten())
        .all(|v| v.is_finite())
}

/// Every evaluation of `b` at `s`: Ok values finite, and Ok at all when `ordinary`.
fn check(
    b: &dyn Bearing,
    s: &JournalState,
    op: Operating,
    ordinary: bool,
) -> Result<(), TestCaseError> {
    let what = || format!("{} at {s:?}, {op:?}", b.name());
    let f = b.force(s, op.speed);
    let fj = b.force_jacobian(s, op.speed);
    let fa = b.force_at(s, op);
    let fja = b.force_jacobian_at(s, op);
    for v in [&f, &fa].into_iter().flatten() {
        prop_assert!(v.iter().all(|x| x.is_finite()), "{}: force {v:?}", what());
    }
    for v in [&fj, &fja].into_iter().flatten() {
        prop_assert!(finite(v), "{}: {v:?}", what());
    }
    if ordinary {
        prop_assert!(
            f.is_ok() && fj.is_ok() && fa.is_ok() && fja.is_ok(),
            "{}: {:?} {:?} {:?} {:?}",
            what(),
            f.err(),
            fj.err(),
            fa.err(),
            fja.err()
        );
    }
    // the force of the Jacobian evaluation is the force
    if let (Ok(a), Ok(b)) = (&f, &fj) {
        prop_assert_eq!(a, &b.force);
    }
    Ok(())
}

/// A state at eccentricity ratio `eps` and angle `th`, velocities (a, b) in units of
/// c x max(|speed|, 100 rad/s).
fn state(c: f64, eps: f64, th: f64, a: f64, b: f64, speed: f64) -> JournalState {
    let v = c * speed.abs().max(100.0);
    JournalState {
        x: eps * c * th.cos(),
        y: eps * c * th.sin(),
        vx: a * v,
        vy: b * v,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn no_force_law_panics_or_returns_a_non_finite_value(
        kind in 0..KINDS,
        p in proptest::array::uniform24(0.0..1.0f64),
        eps in 0.0..0.99f64, th in -4.0..4.0f64, va in -10.0..10.0f64, vb in -10.0..10.0f64,
        speed in prop_oneof![Just(0.0), -5000.0..5000.0f64],
        current in 0.0..5.0f64,
        wall in 1.0..12.0f64,
        fast in proptest::bool::ANY,
    ) {
        let law = law(&spec(kind, &p));
        let law = law.as_ref();
        let c = scale(law);
        let op = Operating { speed, current };
        // ordinary states: every evaluation succeeds
        check(law, &state(c, eps, th, va, vb, speed), op, true)?;
        // at the centre, at rest
        check(law, &state(c, 0.0, th, 0.0, 0.0, speed), op, true)?;
        // a hair from the wall (1 - 10^-wall), slow or fast (1e6 c omega): finite or refused
        let v = if fast { 1e6 } else { 1.0 };
        check(law, &state(c, 1.0 - 10f64.powf(-wall), th, v * va, v * vb, speed), op, false)?;
        // extreme speeds and currents: finite or refused
        for (w, i) in [(1e8, current), (speed, 1e4), (-1e8, 0.0)] {
            check(law, &state(c, eps, th, va, vb, w), Operating { speed: w, current: i }, false)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The lanes of 1..4 short bearings: every lane not flagged for the scalar law is finite;
    /// an ordinary state is never flagged.
    #[test]
    fn short_lanes_are_finite_and_flag_only_irregular_states(
        ps in proptest::collection::vec(proptest::array::uniform24(0.0..1.0f64), 1..=LANES),
        st in proptest::collection::vec((0.0..1.0f64, -4.0..4.0f64, -10.0..10.0f64, -10.0..10.0f64), LANES),
        speed in -5000.0..5000.0f64,
        extreme in proptest::bool::ANY,
    ) {
        let laws: Vec<ShortBearing> = ps.iter().map(|p| match spec(0, p) { BearingSpec::Short(s) => ShortBearing::new(&s).unwrap(), _ => unreachable!() }).collect();
        let refs: Vec<&ShortBearing> = laws.iter().collect();
        let batch = ShortBatch::new(&refs).unwrap();
        let states: Vec<JournalState> = laws.iter().zip(&st).map(|(l, &(e, th, a, b))| {
            let e = if extreme { 1.0 - 1e-12 * e } else { 0.99 * e };
            state(l.clearance(), e, th, a, b, speed)
        }).collect();
        let mut out = [ForceJacobian::default(); LANES];
        let flagged = batch.eval(&states, speed, &mut out);
        for (l, s) in states.iter().enumerate() {
            if flagged & (1 << l) != 0 {
                // for the scalar law: only states at the wall or a degenerate squeeze-wedge vector
                let (ga, gb) = (2.0 * s.vx + speed * s.y, 2.0 * s.vy - speed * s.x);
                prop_assert!(extreme || !(ga * ga + gb * gb).is_normal(), "lane {l} flagged at {s:?}");
                continue;
            }
            // (that it is the scalar law's result is short.rs's batch test)
            prop_assert!(finite(&out[l]), "lane {l}: {:?}", out[l]);
        }
    }

    /// The lanes of 1..4 finite bearings on their tables and the table lookup itself: finite
    /// wherever they answer (the lookup says None outside the table and at A = B = 0).
    #[test]
    fn table_lookup_and_lanes_are_finite(
        p in proptest::array::uniform24(0.0..1.0f64),
        st in proptest::collection::vec((0.0..1.0f64, -4.0..4.0f64, -10.0..10.0f64, -10.0..10.0f64), LANES),
        ab in (-1e6..1e6f64, -1e6..1e6f64),
        n in 1..=LANES,
        speed in prop_oneof![Just(0.0), -5000.0..5000.0f64],
    ) {
        let BearingSpec::Finite(f) = spec(6, &p) else { unreachable!() };
        let b = FiniteBearing::with_cache(&f, &Cache::Off).unwrap();
        let tab = b.table().expect("a table");
        let em = tab.max_eccentricity();
        for &(e, th, _, _) in &st {
            let eps = em * e;
            let (xx, yy) = (eps * th.cos(), eps * th.sin());
            for (a, bb) in [ab, (0.0, 0.0), (1e-300, 0.0), (ab.0 * 1e300, ab.1)] {
                if let Some(r) = tab.eval(xx, yy, eps, (a, bb)) {
                    let all = r.phi.iter().chain(&r.d_x).chain(&r.d_y).chain(&r.d_a).chain(&r.d_b);
                    prop_assert!(all.clone().all(|v| v.is_finite()), "({xx}, {yy}, {a}, {bb}): {r:?}");
                } else {
                    // None only at A = B = 0 (underflow included) or a squeeze beyond the range
                    let g2 = a * a + bb * bb;
                    prop_assert!(!(g2 > 0.0 && g2.is_finite()), "None at ({xx}, {yy}, {a}, {bb})");
                }
            }
        }
        let laws = vec![b; n];
        let refs: Vec<&FiniteBearing> = laws.iter().collect();
        let batch = TableBatch::new(&refs).unwrap();
        let c = laws[0].clearance();
        let states: Vec<JournalState> = st[..n].iter().map(|&(e, th, a, bv)| state(c, 0.99 * em * e, th, a, bv, speed)).collect();
        let mut out = [ForceJacobian::default(); LANES];
        let flagged = batch.eval(&states, speed, &mut out);
        for (l, o) in out.iter().enumerate().take(n) {
            if flagged & (1 << l) == 0 {
                prop_assert!(finite(o), "lane {l}: {o:?}");
            }
        }
    }
}
