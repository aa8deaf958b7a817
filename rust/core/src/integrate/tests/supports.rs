//! A nonlinear law between a journal and a support mass: the law sees the relative state and
//! acts +F on the journal and -F on the support. Checked on a two-mass system (a rotor mass on a
//! housing that sits on a spring to ground) against its closed-form frequencies and against the
//! same linear coupling assembled into K.

use faer::Mat;

use crate::fe::assemble::Assembled;
use crate::integrate::profile::SpeedProfile;
use crate::integrate::testutil::*;
use crate::integrate::{InitialState, NewmarkOptions, RecordOptions, Simulator};

const M1: f64 = 2.0; // kg, the journal
const M2: f64 = 0.5; // kg, the housing
const K1: f64 = 4e5; // N/m, the law's small-motion stiffness
const K2: f64 = 1e6; // N/m, housing to ground

/// Node 0: the journal, node 1: the housing; rotations light and stiff (uncoupled). The law
/// between them is given (k3: its cubic hardening) or, with `linear`, assembled into K.
fn two_mass(k3: f64, linear: bool) -> Assembled {
    let m = diag(&[M1, M1, 1e-4, 1e-4, M2, M2, 1e-4, 1e-4]);
    let mut k = diag(&[0.0, 0.0, 1e3, 1e3, K2, K2, 1e3, 1e3]);
    let mut asm = assembled(m, Mat::zeros(8, 8), k.clone(), Mat::zeros(8, 8));
    if linear {
        for (a, b) in [(0, 4), (1, 5)] {
            k[(a, a)] += K1;
            k[(b, b)] += K1;
            k[(a, b)] -= K1;
            k[(b, a)] -= K1;
        }
        asm.k = crate::linalg::SparseMatrix::from_dense(&k);
    } else {
        let mut b = nonlinear(0, CubicBearing::new(K1, k3, 0.0, 0.0, 1e-3));
        b.support = Some((4, 5));
        asm.bearings.push(b);
    }
    asm
}

/// Closed-form frequencies (rad/s) and mode shapes (journal, housing) of the two-mass system.
fn modes() -> [(f64, [f64; 2]); 2] {
    // det(K - w^2 M) = 0 with K = [[k1, -k1], [-k1, k1 + k2]], M = diag(m1, m2)
    let (a, b, c) = (M1 * M2, -(K1 * M2 + (K1 + K2) * M1), K1 * K2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w2 = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
    w2.map(|w2| (w2.sqrt(), [1.0, (K1 - w2 * M1) / K1]))
}

fn free_response(asm: &Assembled, q0: [f64; 2], dt: f64, t_end: f64) -> crate::integrate::Response {
    let opts = NewmarkOptions {
        record: RecordOptions {
            dofs: Some(vec![0, 4]),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut q = vec![0.0; 8];
    q[0] = q0[0];
    q[4] = q0[1];
    let init = InitialState::Given {
        time: 0.0,
        phi: 0.0,
        q,
        v: vec![0.0; 8],
    };
    let out =
        Simulator::new(asm, opts)
            .unwrap()
            .run(&SpeedProfile::Constant(0.0), t_end, dt, &init);
    assert!(out.error.is_none(), "{:?}", out.error);
    out.response
}

#[test]
fn linear_law_on_a_support_is_the_coupling_assembled_in_k() {
    let (w2, _) = modes()[1];
    let dt = 2.0 * std::f64::consts::PI / w2 / 60.0;
    let a = free_response(&two_mass(0.0, false), [2e-5, -1e-5], dt, 0.05);
    let b = free_response(&two_mass(0.0, true), [2e-5, -1e-5], dt, 0.05);
    let err =
        a.q.iter()
            .zip(&b.q)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("law on a support vs the same coupling in K: {err:.1e} m of 2e-5 m");
    assert!(err < 1e-12, "{err:e}");
}

#[test]
fn two_mass_frequencies_match_the_closed_form() {
    for (w, shape) in modes() {
        let period = 2.0 * std::f64::consts::PI / w;
        let dt = period / 400.0;
        // a small motion in one mode shape, the relative motion of amplitude amp: k3 amp^2 / k1
        // = 1e-4
        let amp = 1e-5;
        let s = amp / (shape[0] - shape[1]).abs();
        let r = free_response(
            &two_mass(1e-4 * K1 / (amp * amp), false),
            [s * shape[0], s * shape[1]],
            dt,
            10.5 * period,
        );
        let x = r.series(0).unwrap();
        let crossings: Vec<f64> = (1..x.len())
            .filter(|&k| x[k - 1] < 0.0 && x[k] >= 0.0)
            .map(|k| r.time[k - 1] + x[k - 1] / (x[k - 1] - x[k]) * (r.time[k] - r.time[k - 1]))
            .collect();
        let measured =
            (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        // the other mass moves in the mode's ratio (in phase or against)
        let h = r.series(4).unwrap();
        let k = (0..x.len())
            .max_by(|&a, &b| x[a].abs().total_cmp(&x[b].abs()))
            .unwrap();
        eprintln!("two-mass mode {w:.2} rad/s: period {measured:.6e} s vs {period:.6e} s; housing/journal {:.4} vs {:.4}", h[k] / x[k], shape[1]);
        // Newmark's period elongation (w dt)^2 / 12 ~ 2e-5 and the cubic term 1e-4
        assert!(
            (measured / period - 1.0).abs() < 2e-4,
            "{measured} vs {period}"
        );
        assert!((h[k] / x[k] - shape[1]).abs() < 1e-3 * shape[1].abs().max(1.0));
    }
}
