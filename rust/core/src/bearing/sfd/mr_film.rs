//! The MR damper film: bi-viscous law with the squeeze shear rate, Gauss-Legendre quadrature in
//! the Sommerfeld variable, split at the yield switch points.

use super::{Cavitation, MrParts, SqueezeFilmDamper};
use crate::bearing::mr::{sommerfeld_arc, symmetric_nodes, FilmSums};
use crate::bearing::roots::{roots_by_sampling, MAX_ROOTS};
use crate::bearing::{ForceJacobian, JournalState};
use std::f64::consts::PI;

/// Film force and Jacobian of a moving journal (v != 0, checked state, current != 0); `None` when
/// the whole film is pre-yield (the caller then uses the closed form with mu_p).
pub(super) fn film(
    d: &SqueezeFilmDamper,
    m: &MrParts,
    e: f64,
    s: &JournalState,
    current: f64,
) -> Option<ForceJacobian> {
    let c = d.spec.clearance;
    let mmf = current.abs() * m.turns;
    let (vx, vy) = (s.vx, s.vy);
    let eps = e / c;
    let be2 = (1.0 - eps) * (1.0 + eps);
    let be = be2.sqrt();
    let (ct, st) = if e > 0.0 {
        (s.x / e, s.y / e)
    } else {
        (1.0, 0.0)
    };
    // The half circle where the gap closes (g > 0), and for the full film also the other half:
    // g = 0 at the ends, where the film is always pre-yield, so that sampling from an end finds
    // the switch next to it however thin the pre-yield zone is.
    let vn = vx.hypot(vy);
    let (p1, p2) = sommerfeld_arc(ct, st, eps, be, vx / vn, vy / vn);
    let arcs: &[(f64, f64)] = match d.spec.cavitation {
        Cavitation::PiFilm => &[(p1, p2)],
        Cavitation::FullFilm => &[(p1, p2), (p2, p1 + 2.0 * PI)],
    };
    let cbe2 = c * be2;
    // The film at the Sommerfeld angle psi: (h, cos T, sin T, 1 + eps cos psi).
    let point = |cp: f64, sp: f64| {
        let den = 1.0 + eps * cp;
        let iden = 1.0 / den;
        let cf = (cp + eps) * iden;
        let sf = be * sp * iden;
        (cbe2 * iden, ct * cf - st * sf, st * cf + ct * sf, den)
    };
    // Newton of the circuit warm-started from the previous point of the search
    let guess = std::cell::Cell::new(0.0);
    let tau0 = |h: f64| {
        let mut b = guess.get();
        let (hf, _) = m.circuit.field_near(h, mmf, &mut b);
        guess.set(b);
        m.fluid.yield_stress(hf).0
    };
    // > 0 where post-yield: (2/3) L (mu_p - mu_f) |g| > h^2 tau0(h)
    let zeta = |psi: f64| {
        let (sp, cp) = psi.sin_cos();
        let (h, ctt, stt, _) = point(cp, sp);
        let g = 2.0 * (vx * ctt + vy * stt);
        m.kflow * g.abs() - h * h * tau0(h)
    };
    // Sub-arcs and their branch.
    const MAX_SUB: usize = 2 * (MAX_ROOTS + 1);
    let mut sub = [(0.0f64, 0.0f64, true); MAX_SUB];
    let mut ns = 0;
    let mut any_post = false;
    for &(a, b) in arcs {
        let mut roots = [0.0; MAX_ROOTS];
        // the integrand is continuous at a switch point: an error d in its angle costs O(d^2)
        let nr = roots_by_sampling(&mut |p| zeta(p), a, b, d.samples, 1e-9, &mut roots);
        let mut lo = a;
        for hi in roots[..nr].iter().copied().chain(std::iter::once(b)) {
            let pre = zeta(0.5 * (lo + hi)) <= 0.0;
            any_post |= !pre;
            sub[ns] = (lo, hi, pre);
            ns += 1;
            lo = hi;
        }
    }
    if !any_post {
        return None;
    }
    let (mu_f, mu_p) = (m.fluid.mu_f, m.fluid.mu_p);
    let yl = 1.5 / d.spec.length;
    let iw0 = 1.0 / (c * c * c * be2 * be2 * be);
    let mut sums = FilmSums::default();
    // warm starts of the circuit, one per side of the symmetric node pairs (nearby gaps in turn)
    let mut guesses = [0.0f64; 2];
    for &(a, b, pre) in &sub[..ns] {
        if b <= a {
            continue;
        }
        let pm = 0.5 * (a + b);
        let hl = 0.5 * (b - a);
        let (spm, cpm) = pm.sin_cos();
        let node = |cp: f64, sp: f64, wj: f64, side: usize| {
            let (h, ctt, stt, den) = point(cp, sp);
            let wt = wj * hl * den * den * iw0;
            let g = 2.0 * (vx * ctt + vy * stt);
            // (mu, dmu/dh at fixed g, mu + |g| dmu/d|g|)
            let (mu, mu_h, mu_v) = if pre {
                (mu_p, 0.0, mu_p)
            } else {
                // mu = mu_f + tau0 / gd_r, gd_r = (2/3) L |g| / h^2: the yield term 3 tau0 h^2 / (2 L |g|)
                let (hf, dhf) = m.circuit.field_near(h, mmf, &mut guesses[side]);
                let (t, dt) = m.fluid.yield_stress(hf);
                let y = yl / g.abs();
                (
                    mu_f + t * h * h * y,
                    (2.0 * h * t + h * h * dt * dhf) * y,
                    mu_f,
                )
            };
            let (fm, q, mm) = (mu * g * wt, (3.0 * mu / h - mu_h) * g * wt, mu_v * wt);
            sums.add(ctt, stt, fm, q, mm);
        };
        symmetric_nodes(&d.nodes, &d.weights, hl, (spm, cpm), node);
    }
    let [f1, f2, q11, q12, q22, m11, m12, m22] = sums.total();
    let k = d.k;
    Some(ForceJacobian {
        force: [-k * f1, -k * f2],
        jac: [
            [-k * q11, -k * q12, -2.0 * k * m11, -2.0 * k * m12],
            [-k * q12, -k * q22, -2.0 * k * m12, -2.0 * k * m22],
        ],
    })
}
