#![allow(clippy::needless_range_loop)]

use super::*;
use crate::bearing::field::{BhCurve, MU0};
use crate::bearing::short::tests::{adaptive, fd_check, lcg_states, piecewise_circle};
use crate::bearing::test_support::{assert_json_round_trip, jac_err, st, vec_err};
use crate::error::Error;
use crate::model::{YieldLaw, YieldLawKind};
use crate::reference::saturating_circuit as circuit;
use proptest::prelude::*;
use std::f64::consts::PI;

/// A Newtonian damper: R = 40 mm, L = 20 mm, c = 0.3 mm, mu = 0.1 Pa s.
fn newtonian(cav: Cavitation) -> SqueezeFilmDamperSpec {
    SqueezeFilmDamperSpec {
        node: 0,
        radius: 0.04,
        length: 0.02,
        clearance: 3e-4,
        viscosity: 0.1,
        cavitation: cav,
        end_seal: EndSeal::Open,
        centring_spring: CentringSpring::default(),
        mr: None,
        support: None,
    }
}

/// The same damper filled with an MR fluid, coil of 200 turns at `current`.
fn mr(cav: Cavitation, current: f64, law: YieldLaw) -> SqueezeFilmDamperSpec {
    let mut s = newtonian(cav);
    s.mr = Some(fluid(law, 200.0, current));
    s
}

/// MR fluid (mu_p = 20 mu_f) with a coil of `turns` at `current` on the test circuit.
fn fluid(law: YieldLaw, turns: f64, current: f64) -> MrDamperFluid {
    let mut m = MrDamperFluid {
        plastic_viscosity_ratio: 20.0,
        yield_law: YieldLawKind::Quadratic,
        yield_coefficient: 0.0,
        yield_exponent: 2.0,
        yield_saturation: None,
        turns,
        current,
        circuit: circuit(),
        magnetic_pull: true,
    };
    m.set_law(law);
    m
}

fn film_only(mut s: SqueezeFilmDamperSpec) -> SqueezeFilmDamperSpec {
    if let Some(m) = s.mr.as_mut() {
        m.magnetic_pull = false;
    }
    s
}

fn laws() -> Vec<YieldLaw> {
    vec![
        YieldLaw::Saturating {
            coefficient: 3.8e-6,
            saturation: 5e4,
        },
        YieldLaw::Quadratic { coefficient: 1e-6 },
        YieldLaw::Power {
            coefficient: 0.05,
            exponent: 1.2,
        },
    ]
}

/// A state at (eps, angle) whirling with speed factors (a, b) of c * omega.
fn state(c: f64, (eps, th, a, b, om): (f64, f64, f64, f64, f64)) -> (JournalState, f64) {
    let vs = c * om.abs().max(100.0);
    (
        st(eps * c * th.cos(), eps * c * th.sin(), a * vs, b * vs),
        vs,
    )
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Radial (outward) and tangential (along the whirl) components of a force at angle th.
fn radial_tangential(f: [f64; 2], th: f64) -> (f64, f64) {
    let (c, s) = (th.cos(), th.sin());
    (f[0] * c + f[1] * s, -f[0] * s + f[1] * c)
}

/// Independent reference: the raw pressure p = (6 mu / h^3)(z^2 - L^2/4) dh/dt with the local
/// apparent viscosity at the squeeze shear rate (4/3) L |dh/dt| / h^2, max(p, 0) for the pi film,
/// the axial integral exact (-L^3/6), T adaptively with break points at the sign changes of dh/dt
/// and at the yield switches (sampling + bisection). Film only (no pull, no spring).
fn brute(d: &SqueezeFilmDamper, s: &JournalState, current: f64) -> [f64; 2] {
    let sp = &d.spec;
    let (c, l, r) = (sp.clearance, sp.length, sp.radius);
    let hh = |t: f64| c - s.x * t.cos() - s.y * t.sin();
    let hdot = |t: f64| -s.vx * t.cos() - s.vy * t.sin();
    let mu_at = |t: f64| -> f64 {
        let (h, hd) = (hh(t), hdot(t));
        match &d.mr {
            Some(m) if current != 0.0 => {
                let tau0 = m
                    .fluid
                    .yield_stress(m.circuit.film(h, current.abs() * m.turns).field)
                    .0;
                let gd = 4.0 / 3.0 * l * hd.abs() / h / h;
                m.fluid.viscosity(gd, tau0).mu
            }
            _ => sp.viscosity,
        }
    };
    let pre = |t: f64| match &d.mr {
        Some(m) if current != 0.0 => {
            let (h, hd) = (hh(t), hdot(t));
            let tau0 = m
                .fluid
                .yield_stress(m.circuit.film(h, current.abs() * m.turns).field)
                .0;
            m.fluid.is_pre_yield(4.0 / 3.0 * l * hd.abs() / h / h, tau0)
        }
        _ => false,
    };
    let f = |t: f64| {
        let h = hh(t);
        // int_{-L/2}^{L/2} p dz = -(L^3 / 6) (6 mu / h^3) dh/dt
        let mut pz = -l.powi(3) / h.powi(3) * mu_at(t) * hdot(t);
        if sp.cavitation == Cavitation::PiFilm {
            pz = pz.max(0.0);
        }
        [
            -r * pz * t.cos() * d.seal_factor,
            -r * pz * t.sin() * d.seal_factor,
        ]
    };
    let sign = |t: f64| hdot(t) > 0.0;
    piecewise_circle(&f, &sign, &pre)
}

#[test]
fn circular_centred_orbit_closed_forms() {
    // Circular centred orbit of radius e at whirl speed w (Vance 1988, ch. 6; San Andres):
    // pi film  F_r = -2 mu R L^3 w eps^2 / (c^2 (1 - eps^2)^2), F_t = -pi mu R L^3 w eps / (2 c^2 (1 - eps^2)^1.5)
    // 2 pi     F_r = 0,                                       F_t = -pi mu R L^3 w eps / (c^2 (1 - eps^2)^1.5)
    let w = 250.0;
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        let spec = newtonian(cav);
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        let (mu, r, l, c) = (spec.viscosity, spec.radius, spec.length, spec.clearance);
        for eps in [0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99] {
            for th in [0.0f64, 1.1, -2.4] {
                let e = eps * c;
                let s = st(
                    e * th.cos(),
                    e * th.sin(),
                    -e * w * th.sin(),
                    e * w * th.cos(),
                );
                let f = d.force(&s, 1234.0).unwrap();
                let (fr, ft) = radial_tangential(f, th);
                let q = 1.0 - eps * eps;
                let k = mu * r * l.powi(3) * w / (c * c);
                let (fr_ex, ft_ex) = match cav {
                    Cavitation::PiFilm => (
                        -2.0 * k * eps * eps / (q * q),
                        -PI * k * eps / (2.0 * q.powf(1.5)),
                    ),
                    Cavitation::FullFilm => (0.0, -PI * k * eps / q.powf(1.5)),
                };
                assert!(
                    rel(ft, ft_ex) < 1e-11,
                    "{cav:?} eps {eps}: F_t {ft} vs {ft_ex}"
                );
                match cav {
                    Cavitation::PiFilm => {
                        assert!(rel(fr, fr_ex) < 1e-10, "eps {eps}: F_r {fr} vs {fr_ex}")
                    }
                    Cavitation::FullFilm => {
                        assert!(fr.abs() < 1e-12 * ft.abs(), "eps {eps}: F_r {fr}")
                    }
                }
                // Against the raw pressure too.
                assert!(vec_err(f, brute(&d, &s, 0.0)) < 1e-11);
            }
        }
    }
}

#[test]
fn centred_linear_coefficients() {
    // C = pi mu R L^3 / c^3 for the 2 pi film, zero stiffness; the pi film: half (averaged).
    for (cav, half) in [(Cavitation::FullFilm, 1.0), (Cavitation::PiFilm, 0.5)] {
        let spec = newtonian(cav);
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        let cc =
            half * PI * spec.viscosity * spec.radius * spec.length.powi(3) / spec.clearance.powi(3);
        let fj = d.force_jacobian(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
        assert_eq!(fj.force, [0.0, 0.0]);
        assert!(rel(-fj.jac[0][2], cc) < 1e-14 && rel(-fj.jac[1][3], cc) < 1e-14);
        assert!(fj.jac[0][3] == 0.0 && fj.jac[1][2] == 0.0);
        assert!(
            fj.jac[0][0] == 0.0
                && fj.jac[0][1] == 0.0
                && fj.jac[1][0] == 0.0
                && fj.jac[1][1] == 0.0
        );
        assert!(rel(d.centred_damping(spec.viscosity), cc) < 1e-14);
        if cav == Cavitation::FullFilm {
            // Full film: linear in v at any position (zero stiffness at the centre for any motion).
            let fj = d.force_jacobian(&st(0.0, 0.0, 0.3, -0.2), 0.0).unwrap();
            assert!(fj.jac[0][0] == 0.0 && fj.jac[1][1] == 0.0);
            assert!(rel(fj.force[0], -cc * 0.3) < 1e-14 && rel(fj.force[1], cc * 0.2) < 1e-14);
        }
    }
}

#[test]
fn end_seals_scale_the_film() {
    let open = SqueezeFilmDamper::new(&newtonian(Cavitation::FullFilm)).unwrap();
    let mut s = newtonian(Cavitation::FullFilm);
    s.end_seal = EndSeal::Clearance {
        gap: 1e-4,
        length: 2e-3,
    };
    let sealed = SqueezeFilmDamper::new(&s).unwrap();
    let b = 0.04 / 2e-3 * (1e-4f64 / 3e-4).powi(3);
    let f = end_seal_factor(0.25, b);
    assert!(rel(sealed.seal_factor(), f) < 1e-15 && f > 1.0);
    let x = st(1e-4, -5e-5, 0.02, 0.01);
    let (a, bb) = (
        open.force_jacobian(&x, 0.0).unwrap(),
        sealed.force_jacobian(&x, 0.0).unwrap(),
    );
    assert!(vec_err(bb.force, [f * a.force[0], f * a.force[1]]) < 1e-14);
    s.end_seal = EndSeal::Sealed;
    let tight = SqueezeFilmDamper::new(&s).unwrap();
    // Tight seals: the short-film damping times the 2-D sealed / open ratio, i.e. the long-film
    // damping 12 pi mu R^3 L / c^3 times the short / finite-open ratio 12 (R/L)^2 (1 - tanh x / x).
    let x = 0.25f64;
    let short = PI * 0.1 * 0.04 * 0.02f64.powi(3) / 3e-4f64.powi(3);
    let long = 12.0 * PI * 0.1 * 0.04f64.powi(3) * 0.02 / 3e-4f64.powi(3);
    let finite_open = long * (1.0 - x.tanh() / x);
    assert!(rel(tight.centred_damping(0.1), long * short / finite_open) < 1e-12);
    assert!(tight.seal_factor() > sealed.seal_factor());
}

#[test]
fn zero_current_equals_newtonian() {
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        for law in laws() {
            let m = SqueezeFilmDamper::new(&mr(cav, 0.0, law)).unwrap();
            let n = SqueezeFilmDamper::new(&newtonian(cav)).unwrap();
            for p in lcg_states(60, 3) {
                let (s, _) = state(3e-4, p);
                assert_eq!(
                    m.force_jacobian(&s, 0.0).unwrap(),
                    n.force_jacobian(&s, 0.0).unwrap()
                );
            }
        }
    }
}

/// The quadrature path on a yield-free fluid reproduces the closed forms.
#[test]
fn quadrature_on_a_newtonian_film_matches_the_closed_form() {
    let (mut wf, mut wj) = (0.0f64, 0.0f64);
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        let spec = mr(cav, 1.0, YieldLaw::Quadratic { coefficient: 0.0 });
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        let n = SqueezeFilmDamper::new(&newtonian(cav)).unwrap();
        let m = d.mr.as_ref().unwrap();
        for p in lcg_states(200, 9) {
            let (s, _) = state(3e-4, p);
            if s.vx == 0.0 && s.vy == 0.0 {
                continue;
            }
            let e = s.x.hypot(s.y);
            let q = mr_film::film(&d, m, e, &s, 1.0).unwrap();
            let r = n.force_jacobian(&s, 0.0).unwrap();
            wf = wf.max(vec_err(q.force, r.force));
            wj = wj.max(jac_err(&q.jac, &r.jac));
        }
    }
    eprintln!("SFD quadrature ({DEFAULT_POINTS} points) on a Newtonian film vs closed form: force {wf:.1e}, Jacobian {wj:.1e}");
    assert!(wf < 1e-12 && wj < 1e-11);
}

#[test]
fn newtonian_matches_brute_force_pressure() {
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        let d = SqueezeFilmDamper::new(&newtonian(cav)).unwrap();
        let mut worst: f64 = 0.0;
        for p in lcg_states(40, 21) {
            let (s, _) = state(3e-4, p);
            worst = worst.max(vec_err(d.force(&s, 0.0).unwrap(), brute(&d, &s, 0.0)));
        }
        eprintln!("SFD {cav:?} Newtonian vs brute force: {worst:.1e}");
        assert!(worst < 1e-11);
    }
}

#[test]
fn mr_matches_brute_force_pressure() {
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        for law in laws() {
            let d = SqueezeFilmDamper::new(&film_only(mr(cav, 0.8, law))).unwrap();
            let mut worst: f64 = 0.0;
            for p in lcg_states(5, 4) {
                for scale in [1.0, 0.05, 5.0] {
                    let (s, _) = state(3e-4, (p.0, p.1, p.2 * scale, p.3 * scale, p.4));
                    worst = worst.max(vec_err(d.force(&s, 0.0).unwrap(), brute(&d, &s, 0.8)));
                }
            }
            eprintln!("SFD MR {cav:?} {law:?}: brute-force worst rel. error {worst:.1e}");
            assert!(worst < 1e-8, "{cav:?} {law:?}: {worst:e}");
        }
    }
}

/// Default Gauss points against 200 per sub-arc, eps up to 0.95, slow to fast squeeze.
#[test]
fn quadrature_convergence() {
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        for law in laws() {
            let b = SqueezeFilmDamper::new(&mr(cav, 1.0, law)).unwrap();
            let fine = b.clone().with_quadrature_points(200).unwrap();
            let mut cases = vec![];
            for p in lcg_states(30, 13) {
                for scale in [1.0, 0.03, 10.0] {
                    let (s, _) = state(3e-4, (p.0, p.1, p.2 * scale, p.3 * scale, p.4));
                    cases.push((s, fine.force_jacobian(&s, 0.0).unwrap()));
                }
            }
            let mut report = vec![];
            for n in [8usize, 12, 16, 24, 32] {
                let bn = b.clone().with_quadrature_points(n).unwrap();
                let (mut wf, mut wj) = (0.0f64, 0.0f64);
                for (s, r) in &cases {
                    let a = bn.force_jacobian(s, 0.0).unwrap();
                    wf = wf.max(vec_err(a.force, r.force));
                    wj = wj.max(jac_err(&a.jac, &r.jac));
                }
                report.push(format!("n={n}: F {wf:.1e} J {wj:.1e}"));
                if n == DEFAULT_POINTS {
                    assert!(
                        wf < 1e-9 && wj < 1e-8,
                        "{cav:?} {law:?} n={n}: {wf:e} {wj:e}"
                    );
                }
            }
            eprintln!("SFD MR {cav:?} {law:?}: {}", report.join(", "));
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let mut worst: f64 = 0.0;
    let mut specs = vec![];
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        let mut n = newtonian(cav);
        n.centring_spring = CentringSpring {
            stiffness: 2e5,
            damping: 30.0,
            preload_x: 1.0,
            preload_y: 40.0,
        };
        specs.push(n.clone());
        n.end_seal = EndSeal::Clearance {
            gap: 1e-4,
            length: 2e-3,
        };
        specs.push(n);
        for law in laws() {
            for current in [0.2, 1.0, -2.0] {
                specs.push(mr(cav, current, law));
            }
        }
    }
    for spec in specs {
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        for p in lcg_states(16, 31) {
            for scale in [1.0, 0.05] {
                let (s, vs) = state(3e-4, (p.0, p.1, p.2 * scale, p.3 * scale, p.4));
                // keep away from rest, where the pi film is not differentiable
                if s.vx.hypot(s.vy) < 1e-2 * vs * scale {
                    continue;
                }
                let err = fd_check(&d, &s, 0.0, vs * scale);
                assert!(err < 1e-6, "{spec:?} state {s:?}: {err:e}");
                worst = worst.max(err);
            }
        }
    }
    eprintln!("SFD FD Jacobian worst rel. error {worst:.1e}");
}

/// The apparent-viscosity film with the squeeze shear rate (4/3) L |dh/dt| / h^2 reproduces the
/// Bingham film to first order in the plug thickness: against the exact Buckingham-Reiner slot
/// flow, integrated over z, the relative error of the yield force falls like Bn^2 (Bingham number
/// Bn = tau0 h^2 / (mu_f L |dh/dt|)).
#[test]
fn squeeze_shear_rate_reproduces_the_bingham_slot_flow() {
    let (mu, l, h, hdot) = (0.1, 0.02, 3e-4, 0.05);
    // exact: G(z) from q = |hdot| z = (G h^3 / 12 mu)(1 - 3 s / 2 + s^3 / 2), s = 2 tau0 / (G h)
    let exact = |tau0: f64| {
        let g_of = |q: f64| {
            let (mut lo, mut hi) = (2.0 * tau0 / h, 12.0 * mu * q / h.powi(3) + 3.0 * tau0 / h);
            for _ in 0..70 {
                let g = 0.5 * (lo + hi);
                let s = 2.0 * tau0 / (g * h);
                let qq = g * h.powi(3) / (12.0 * mu) * (1.0 - 1.5 * s + 0.5 * s.powi(3));
                if qq > q {
                    hi = g
                } else {
                    lo = g
                }
            }
            0.5 * (lo + hi)
        };
        // f = int p dz = 2 int_0^{L/2} z G dz
        adaptive(
            &|z: f64| [2.0 * z * g_of(hdot * z)],
            0.0,
            0.5 * l,
            1e-13 * mu * l.powi(3) * hdot / h.powi(3),
        )[0]
    };
    let newt = mu * l.powi(3) * hdot / h.powi(3);
    let mut last = f64::INFINITY;
    for bn in [0.3, 0.1, 0.03, 0.01] {
        let tau0 = bn * mu * l * hdot / (h * h);
        let gd = 4.0 / 3.0 * l * hdot / (h * h);
        let model = (mu + tau0 / gd) * l.powi(3) * hdot / h.powi(3);
        let (ye, ym) = (exact(tau0) - newt, model - newt);
        let err = (ym - ye).abs() / ye;
        eprintln!(
            "Bingham number {bn}: yield force, model / exact - 1 = {:+.2e}",
            ym / ye - 1.0
        );
        assert!(
            err < 0.5 * bn * bn * (1.0 + (1.0 / bn).ln()),
            "Bn {bn}: {err:e}"
        );
        assert!(err < last);
        last = err;
    }
}

#[test]
fn dissipation_grows_with_current() {
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        for law in laws() {
            let d = SqueezeFilmDamper::new(&film_only(mr(cav, 1.0, law))).unwrap();
            for p in lcg_states(12, 41) {
                let (s, _) = state(3e-4, p);
                let mut last = 0.0;
                for current in [0.0, 0.1, 0.3, 1.0, 3.0] {
                    let f = d
                        .force_at(
                            &s,
                            Operating {
                                speed: 0.0,
                                current,
                            },
                        )
                        .unwrap();
                    let power = -(f[0] * s.vx + f[1] * s.vy);
                    assert!(
                        power >= last * (1.0 - 1e-12),
                        "{law:?} I={current}: {power} < {last}"
                    );
                    last = power;
                }
            }
        }
    }
}

#[test]
fn current_is_an_input_of_each_call() {
    let spec = mr(Cavitation::PiFilm, 0.7, laws()[0]);
    let d = SqueezeFilmDamper::new(&spec).unwrap();
    let s = st(1e-4, -0.5e-4, 0.03, 0.01);
    for current in [0.0, 0.3, 1.5] {
        let mut sp = spec.clone();
        sp.mr.as_mut().unwrap().current = current;
        let rebuilt = SqueezeFilmDamper::new(&sp).unwrap();
        assert_eq!(
            d.force_jacobian_at(
                &s,
                Operating {
                    speed: 10.0,
                    current
                }
            )
            .unwrap(),
            rebuilt.force_jacobian(&s, 10.0).unwrap()
        );
    }
    assert_eq!(d.nominal_current(), 0.7);
    // The sign of the current does not matter.
    let a = d
        .force_jacobian_at(
            &s,
            Operating {
                speed: 0.0,
                current: 0.9,
            },
        )
        .unwrap();
    let b = d
        .force_jacobian_at(
            &s,
            Operating {
                speed: 0.0,
                current: -0.9,
            },
        )
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn spring_and_pull_are_part_of_the_force() {
    let mut spec = mr(Cavitation::PiFilm, 1.0, laws()[0]);
    spec.centring_spring = CentringSpring {
        stiffness: 3e5,
        damping: 50.0,
        preload_x: -2.0,
        preload_y: 45.0,
    };
    let d = SqueezeFilmDamper::new(&spec).unwrap();
    let s = st(1.2e-4, -0.7e-4, 0.02, -0.04);
    let all = d.force_jacobian(&s, 0.0).unwrap();
    let film = SqueezeFilmDamper::new(&film_only({
        let mut x = spec.clone();
        x.centring_spring = CentringSpring::default();
        x
    }))
    .unwrap()
    .force_jacobian(&s, 0.0)
    .unwrap();
    let ci = MagneticCircuit::new(&circuit()).unwrap();
    let pull = ci.pull(0.04, 3e-4, s.x, s.y, 200.0, ci.default_pull_points());
    let spring = [
        -2.0 - 3e5 * s.x - 50.0 * s.vx,
        45.0 - 3e5 * s.y - 50.0 * s.vy,
    ];
    for i in 0..2 {
        let ex = film.force[i] + pull.force[i] + spring[i];
        assert!((all.force[i] - ex).abs() < 1e-12 * all.force[i].abs().max(1.0));
    }
    assert!(
        (all.jac[0][0] - (film.jac[0][0] + pull.jac[0][0] - 3e5)).abs()
            < 1e-9 * all.jac[0][0].abs()
    );
    assert!((all.jac[1][3] - (film.jac[1][3] - 50.0)).abs() < 1e-12 * all.jac[1][3].abs());
    // The pull pulls towards the wall; at the centre it is the circuit's negative stiffness.
    assert!(pull.force[0] * s.x + pull.force[1] * s.y > 0.0);
    let c0 = d.force_jacobian(&st(0.0, 0.0, 0.0, 0.0), 0.0).unwrap();
    assert!(rel(c0.jac[0][0], ci.centre_stiffness(0.04, 3e-4, 200.0) - 3e5) < 1e-9);
    assert_eq!(c0.force, [-2.0, 45.0]);
}

#[test]
fn bad_input_names_the_field() {
    type Edit = Box<dyn Fn(&mut SqueezeFilmDamperSpec)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("radius", Box::new(|s| s.radius = 0.0)),
        ("length", Box::new(|s| s.length = f64::NAN)),
        ("clearance", Box::new(|s| s.clearance = -1.0)),
        ("clearance", Box::new(|s| s.clearance = 1.0)),
        ("viscosity", Box::new(|s| s.viscosity = f64::INFINITY)),
        (
            "end_seal.gap",
            Box::new(|s| {
                s.end_seal = EndSeal::Clearance {
                    gap: 0.0,
                    length: 1e-3,
                }
            }),
        ),
        (
            "end_seal.length",
            Box::new(|s| {
                s.end_seal = EndSeal::Clearance {
                    gap: 1e-4,
                    length: f64::NAN,
                }
            }),
        ),
        (
            "centring_spring.stiffness",
            Box::new(|s| s.centring_spring.stiffness = -1.0),
        ),
        (
            "centring_spring.damping",
            Box::new(|s| s.centring_spring.damping = f64::NAN),
        ),
        (
            "centring_spring.preload_y",
            Box::new(|s| s.centring_spring.preload_y = f64::INFINITY),
        ),
        (
            "mr.plastic_viscosity_ratio",
            Box::new(|s| s.mr.as_mut().unwrap().plastic_viscosity_ratio = 1.0),
        ),
        (
            "mr.plastic_viscosity_ratio",
            Box::new(|s| s.mr.as_mut().unwrap().plastic_viscosity_ratio = f64::INFINITY),
        ),
        (
            "mr.turns",
            Box::new(|s| s.mr.as_mut().unwrap().turns = -5.0),
        ),
        (
            "mr.current",
            Box::new(|s| s.mr.as_mut().unwrap().current = f64::NAN),
        ),
        (
            "mr.current",
            Box::new(|s| s.mr.as_mut().unwrap().current = 1e307),
        ),
        (
            "mr.yield_coefficient",
            Box::new(|s| {
                s.mr.as_mut()
                    .unwrap()
                    .set_law(YieldLaw::Quadratic { coefficient: -1.0 })
            }),
        ),
        (
            "mr.yield_saturation",
            Box::new(|s| {
                s.mr.as_mut().unwrap().set_law(YieldLaw::Saturating {
                    coefficient: 1e-6,
                    saturation: 0.0,
                })
            }),
        ),
        (
            "mr.yield_saturation",
            Box::new(|s| {
                let m = s.mr.as_mut().unwrap();
                m.yield_law = YieldLawKind::Saturating;
                m.yield_saturation = None;
            }),
        ),
        (
            "mr.yield_exponent",
            Box::new(|s| {
                s.mr.as_mut().unwrap().set_law(YieldLaw::Power {
                    coefficient: 1.0,
                    exponent: f64::NAN,
                })
            }),
        ),
        (
            "mr.circuit.pole_length",
            Box::new(|s| s.mr.as_mut().unwrap().circuit.pole_length = 0.011),
        ),
        (
            "mr.circuit.gaps",
            Box::new(|s| s.mr.as_mut().unwrap().circuit.gaps = 0),
        ),
        (
            "mr.circuit.iron.relative_permeability",
            Box::new(|s| {
                s.mr.as_mut().unwrap().circuit.iron = BhCurve::Linear {
                    relative_permeability: f64::NAN,
                }
            }),
        ),
    ];
    for (field, edit) in cases {
        let mut s = mr(Cavitation::PiFilm, 1.0, laws()[0]);
        edit(&mut s);
        match SqueezeFilmDamper::new(&s) {
            Err(Error::InvalidModel {
                field: f, value, ..
            }) => {
                assert_eq!(f, field);
                assert!(!value.is_empty());
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    let d = SqueezeFilmDamper::new(&mr(Cavitation::PiFilm, 1.0, laws()[0])).unwrap();
    assert!(
        d.clone().with_quadrature_points(0).is_err()
            && d.clone().with_quadrature_points(257).is_err()
    );
    assert!(d.clone().with_pull_points(2).is_err() && d.clone().with_pull_points(5000).is_err());
    assert!(
        d.clone().with_switch_samples(1).is_err()
            && d.clone().with_switch_samples(100_000).is_err()
    );
    // L/D > 0.5 warns.
    let mut long = newtonian(Cavitation::PiFilm);
    long.length = 0.05;
    assert_eq!(SqueezeFilmDamper::new(&long).unwrap().warnings().len(), 1);
    assert!(d.warnings().is_empty());
}

/// Finite in, finite out, or a clear error: never NaN, never a silently wrong finite value.
#[test]
fn extreme_states_are_finite_or_errors() {
    let c = 3e-4;
    let mut specs = vec![
        newtonian(Cavitation::PiFilm),
        newtonian(Cavitation::FullFilm),
    ];
    for cav in [Cavitation::PiFilm, Cavitation::FullFilm] {
        specs.push(mr(cav, 1.0, laws()[0]));
    }
    for spec in specs {
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        for s in [
            st(f64::NAN, 0.0, 0.0, 0.0),
            st(0.0, 0.0, f64::INFINITY, 0.0),
            st(0.0, 0.0, 0.0, f64::NAN),
        ] {
            assert!(matches!(d.force(&s, 0.0), Err(Error::InvalidState { .. })));
        }
        assert!(matches!(
            d.force(&st(0.0, 0.0, 0.0, 0.0), f64::NAN),
            Err(Error::InvalidState { .. })
        ));
        assert!(matches!(
            d.force(&st(c, 0.0, 0.0, 0.0), 0.0),
            Err(Error::Contact { .. })
        ));
        assert!(matches!(
            d.force_at(
                &st(0.0, 0.0, 0.0, 0.0),
                Operating {
                    speed: 0.0,
                    current: f64::NAN
                }
            ),
            Err(Error::InvalidModel { .. })
        ));
        for s in [
            st(0.3 * c, 0.1 * c, 1e300, 0.0),
            st(0.3 * c, 0.1 * c, 0.0, -1e300),
            st(0.3 * c, 0.1 * c, 1e-300, 1e-300),
            st((1.0 - 1e-15) * c, 0.0, 1.0, 1.0),
            st(0.5 * c, 0.0, 1e150, 1e150),
        ] {
            for current in [0.0, 1.0, 1e150] {
                match d.force_jacobian_at(
                    &s,
                    Operating {
                        speed: 1e300,
                        current,
                    },
                ) {
                    Ok(fj) => assert!(
                        fj.force
                            .iter()
                            .chain(fj.jac.iter().flatten())
                            .all(|v| v.is_finite()),
                        "{s:?}: {fj:?}"
                    ),
                    Err(Error::InvalidState { .. }) => {}
                    Err(e) => panic!("{s:?} I {current}: {e}"),
                }
            }
        }
        // A large but representable velocity: the film force is returned, not lost.
        let fj = d
            .force_jacobian(&st(0.3 * c, 0.1 * c, 0.0, 1e100), 0.0)
            .unwrap();
        assert!(fj.force[1] < -1e100);
    }
}

/// The mid-plane pressure, integrated over the film (parabolic in z: (2/3) L p(z = 0)), gives
/// the film force.
#[test]
fn pressure_integrates_to_the_film_force() {
    let mut specs = vec![
        newtonian(Cavitation::PiFilm),
        film_only(mr(Cavitation::FullFilm, 0.7, laws()[0])),
    ];
    let mut sealed = film_only(mr(Cavitation::PiFilm, 0.4, laws()[1]));
    sealed.end_seal = EndSeal::Clearance {
        gap: 1e-4,
        length: 2e-3,
    };
    specs.push(sealed);
    for spec in specs {
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        let current = d.nominal_current();
        let s = st(1e-4, -0.6e-4, 0.03, 0.02);
        let n = 20000;
        let (mut fx, mut fy) = (0.0, 0.0);
        for k in 0..n {
            let t = (k as f64 + 0.5) * 2.0 * PI / n as f64;
            let p = d.pressure(&s, current, t, 0.0).unwrap() * 2.0 / 3.0 * spec.length;
            fx -= spec.radius * p * t.cos() * 2.0 * PI / n as f64;
            fy -= spec.radius * p * t.sin() * 2.0 * PI / n as f64;
        }
        let f = SqueezeFilmDamper::new(&film_only(spec.clone()))
            .unwrap()
            .force(&s, 0.0)
            .unwrap();
        assert!(vec_err([fx, fy], f) < 1e-5, "{spec:?}: {fx} {fy} vs {f:?}");
        assert_eq!(
            d.pressure(&s, current, 1.0, 0.5 * spec.length).unwrap(),
            0.0
        );
        assert!(d.pressure(&s, current, 1.0, spec.length).is_err());
        assert!(d.pressure(&s, f64::NAN, 1.0, 0.0).is_err());
        assert!(d
            .pressure(&st(3e-4, 0.0, 0.0, 0.0), current, 1.0, 0.0)
            .is_err());
    }
}

#[test]
fn serde_round_trip() {
    let mut s = mr(Cavitation::FullFilm, 0.4, laws()[1]);
    s.end_seal = EndSeal::Clearance {
        gap: 1e-4,
        length: 2e-3,
    };
    s.centring_spring.stiffness = 1e5;
    assert_json_round_trip(&s);
    let minimal: SqueezeFilmDamperSpec = serde_json::from_str(
        r#"{"node": 3, "radius": 0.04, "length": 0.02, "clearance": 3e-4, "viscosity": 0.1}"#,
    )
    .unwrap();
    assert!(serde_json::from_str::<SqueezeFilmDamperSpec>(r#"{"node": 3, "radius": 0.04, "length": 0.02, "clearance": 3e-4, "viscosity": 0.1, "viscosty": 1}"#).is_err());
    assert_eq!(minimal.cavitation, Cavitation::PiFilm);
    assert_eq!(minimal.end_seal, EndSeal::Open);
    assert!(minimal.mr.is_none());
    let sealed: EndSeal = serde_json::from_str(r#"{"seal": "sealed"}"#).unwrap();
    assert_eq!(sealed, EndSeal::Sealed);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn rotational_invariance(eps in 0.0..0.95f64, th in -PI..PI, a in -2.0..2.0f64, b in -2.0..2.0f64,
                             rot in -PI..PI, which in 0usize..5) {
        let spec = match which {
            0 => newtonian(Cavitation::PiFilm),
            1 => newtonian(Cavitation::FullFilm),
            2 => mr(Cavitation::PiFilm, 0.8, laws()[0]),
            3 => mr(Cavitation::FullFilm, 0.5, laws()[1]),
            _ => mr(Cavitation::PiFilm, 2.0, laws()[2]),
        };
        let d = SqueezeFilmDamper::new(&spec).unwrap();
        let (s, _) = state(3e-4, (eps, th, a, b, 300.0));
        let (c, sn) = (rot.cos(), rot.sin());
        let r = |x: f64, y: f64| (c * x - sn * y, sn * x + c * y);
        let (x, y) = r(s.x, s.y);
        let (vx, vy) = r(s.vx, s.vy);
        let f = d.force(&s, 0.0).unwrap();
        let g = d.force(&st(x, y, vx, vy), 0.0).unwrap();
        let (fx, fy) = r(f[0], f[1]);
        let scale = f[0].hypot(f[1]).max(1e-300);
        prop_assert!((fx - g[0]).hypot(fy - g[1]) <= 1e-9 * scale, "{:e}", (fx - g[0]).hypot(fy - g[1]) / scale);
    }

    #[test]
    fn mr_jacobian_matches_finite_differences(eps in 0.0..0.9f64, th in -PI..PI, a in -2.0..2.0f64, b in -2.0..2.0f64,
                                              current in 0.05..3.0f64, which in 0usize..6) {
        let cav = if which % 2 == 0 { Cavitation::PiFilm } else { Cavitation::FullFilm };
        let d = SqueezeFilmDamper::new(&mr(cav, current, laws()[which / 2])).unwrap();
        let (s, vs) = state(3e-4, (eps, th, a, b, 300.0));
        prop_assume!(s.vx.hypot(s.vy) > 1e-2 * vs);
        let err = fd_check(&d, &s, 0.0, vs);
        prop_assert!(err < 1e-6, "FD error {err:e}");
    }
}

#[test]
fn mu0_is_the_si_value() {
    assert!((MU0 / (4e-7 * PI) - 1.0).abs() < 1e-9);
}

/// The MR damper proposed for an example rotor (R = 35 mm, L = 20 mm, c = 0.5 mm, 15 turns):
/// its equivalent coefficients on circular centred orbits at 0 and 1 A, the figures the rotor
/// estimate is built on. At 0 A the pi-film closed form holds; at 1 A the yield force raises the
/// damping several times at the small orbits of a damped critical speed.
#[test]
fn example_damper_equivalent_damping() {
    let spec = SqueezeFilmDamperSpec {
        node: 0,
        radius: 0.035,
        length: 0.02,
        clearance: 5e-4,
        viscosity: 0.1,
        cavitation: Cavitation::PiFilm,
        end_seal: EndSeal::Open,
        centring_spring: CentringSpring::default(),
        mr: Some(fluid(
            YieldLaw::Saturating {
                coefficient: 3.8e-6,
                saturation: 5e4,
            },
            15.0,
            0.0,
        )),
        support: None,
    };
    let d = SqueezeFilmDamper::new(&spec).unwrap();
    let coeffs = |current: f64, r: f64, w: f64| {
        crate::bearing::linear::circular_orbit_coefficients(
            &mut |s| {
                d.force_at(
                    s,
                    Operating {
                        speed: 0.0,
                        current,
                    },
                )
            },
            r,
            w,
            1,
        )
        .unwrap()
    };
    let c0 = |eps: f64| {
        PI * 0.1 * 0.035 * 0.02f64.powi(3) / (2.0 * 5e-4f64.powi(3) * (1.0 - eps * eps).powf(1.5))
    };
    for (r, w) in [(7e-5, 198.0), (2.2e-5, 341.0)] {
        let a = coeffs(0.0, r, w);
        assert!(rel(a.damping, c0(r / 5e-4)) < 1e-12);
        let b = coeffs(1.0, r, w);
        eprintln!("example damper, orbit {r:e} m at {w} rad/s: c_eq {:.0} N s/m at 0 A, {:.0} N s/m at 1 A; k_eq {:.3e} / {:.3e} N/m", a.damping, b.damping, a.stiffness, b.stiffness);
        assert!(b.damping > 3.0 * a.damping && b.stiffness > a.stiffness);
    }
    let f = d.circuit().unwrap().film(5e-4, 15.0);
    eprintln!(
        "example damper at 1 A: B {:.3} T, H {:.0} A/m, tau0 {:.0} Pa on the nominal gap",
        f.flux_density,
        f.field,
        d.fluid().unwrap().yield_stress(f.field).0
    );
}
