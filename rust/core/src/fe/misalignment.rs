//! Rigid-coupling misalignment (paper section 4, eq. 13): the prescribed offset d(phi) of flange node b relative
//! to flange node a, its time derivatives, and the resulting load on the global DOFs.
//!
//! With the shaft angle phi (rad), radial offset dr (m) at phase phi_r and angular misalignment
//! da (rad) at phase phi_a (paper eq. 13, read physically):
//!
//! ```text
//! du  =  dr cos(phi + phi_r)      du' = -da sin(phi + phi_a)
//! dv  =  dr sin(phi + phi_r)      dv' =  da cos(phi + phi_a)
//! ```
//!
//! In the crate DOFs `[x, y, rx, ry]` (`rx = -dv/dz`, `ry = du/dz`) this is
//! `d = [du, dv, -dv', du']`.
//!
//! Both vectors are fixed in the rotor and turn with the spin (from +x towards +y as phi grows),
//! like an unbalance; at equal phases the slope vector (du', dv') is 90 degrees ahead of the offset
//! (du, dv), as in the matrix of the paper's eq. 13.
//!
//! The constraint `q_b = q_a + d(phi)` is eliminated: the elements attached to node b see
//! `q_a + d`, which moves `K_b d + (C_b + speed G_b) d' + M_b d''` to the right-hand side
//! ([`MisalignmentModel::Constraint`]); the paper's form keeps only `-K_b d`
//! ([`MisalignmentModel::StiffnessOnly`]).

use crate::fe::{Assembled, CouplingLoad};
use crate::model::{MisalignmentModel, RigidCoupling};

/// Offset of flange b relative to flange a in DOFs `[x, y, rx, ry]` (m, m, rad, rad), and its
/// first and second time derivatives, for the shaft angle `phi` (rad), speed `phidot` (rad/s) and
/// angular acceleration `phiddot` (rad/s^2). Chain rule: `d' = d_phi phidot`,
/// `d'' = d_phiphi phidot^2 + d_phi phiddot`.
pub fn offset(
    c: &RigidCoupling,
    phi: f64,
    phidot: f64,
    phiddot: f64,
) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (sr, cr) = (phi + c.radial_phase).sin_cos();
    let (sa, ca) = (phi + c.angular_phase).sin_cos();
    offset_from(c, (sr, cr), (sa, ca), phidot, phiddot)
}

/// [`offset`] from the sines and cosines of phi + phi_r and phi + phi_a.
#[inline]
fn offset_from(
    c: &RigidCoupling,
    (sr, cr): (f64, f64),
    (sa, ca): (f64, f64),
    phidot: f64,
    phiddot: f64,
) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (dr, da) = (c.radial_offset, c.angular_offset);
    // d(phi) and its derivatives with respect to phi.
    let d = [dr * cr, dr * sr, -da * ca, -da * sa];
    let d1 = [-dr * sr, dr * cr, da * sa, -da * ca];
    let d2 = [-dr * cr, -dr * sr, da * ca, da * sa];
    let mut v = [0.0; 4];
    let mut a = [0.0; 4];
    for i in 0..4 {
        v[i] = d1[i] * phidot;
        a[i] = d2[i] * phidot * phidot + d1[i] * phiddot;
    }
    (d, v, a)
}

/// (sin, cos) of theta + p from (sin, cos) of theta and of p.
#[inline(always)]
fn rotate((s, c): (f64, f64), (sp, cp): (f64, f64)) -> (f64, f64) {
    (s * cp + c * sp, c * cp - s * sp)
}

/// Steps between two direct evaluations of [`SinCosRecurrence`]: the rotations' rounding errors
/// add up to about this many ulp at most before the next anchor.
pub const REANCHOR_STEPS: u32 = 32;

/// sin and cos of a shaft angle that advances by equal increments (constant speed, fixed step):
/// the last value rotated by the increment (four products) instead of libm's sin and cos. The
/// recurrence follows its own angle (the anchor plus k increments) and is used only while the
/// angle asked for agrees with it to the rounding of the angle (4 eps max(|phi|, 1)); else (speed
/// change, another step size, a retried step) and every [`REANCHOR_STEPS`] steps it evaluates
/// directly and anchors there, so that its error stays at a few ulp over a run of any length.
#[derive(Debug, Clone, Copy)]
pub struct SinCosRecurrence {
    /// the angle of `sc` (rad), the increment (rad) and (sin, cos) of both
    phi: f64,
    sc: (f64, f64),
    d: f64,
    rot: (f64, f64),
    /// rotations since the anchor
    k: u32,
}

impl Default for SinCosRecurrence {
    fn default() -> Self {
        SinCosRecurrence {
            phi: f64::NAN,
            sc: (0.0, 1.0),
            d: f64::NAN,
            rot: (0.0, 1.0),
            k: REANCHOR_STEPS,
        }
    }
}

impl SinCosRecurrence {
    /// (sin phi, cos phi) to within a few ulp (of 1) and 4 eps max(|phi|, 1) of angle.
    #[inline]
    pub fn sin_cos(&mut self, phi: f64) -> (f64, f64) {
        let next = self.phi + self.d;
        let on_track = (phi - next).abs() <= 4.0 * f64::EPSILON * phi.abs().max(1.0);
        if on_track && self.k < REANCHOR_STEPS {
            self.sc = rotate(self.sc, self.rot);
            self.phi = next;
            self.k += 1;
        } else {
            if !on_track {
                self.d = phi - self.phi;
                self.rot = if self.d.is_finite() {
                    self.d.sin_cos()
                } else {
                    (0.0, 1.0)
                };
            }
            self.sc = phi.sin_cos();
            self.phi = phi;
            self.k = 0;
        }
        self.sc
    }
}

/// Add the load (N, N m) of one misaligned coupling to `out` (length n_dof):
/// `-(K_b d + (C_b + phidot G_b) d' + M_b d'')` for the constraint model, `-K_b d` for the
/// stiffness-only model. No allocation; touches only `load.rows`.
pub fn add_coupling_load(
    load: &CouplingLoad,
    model: MisalignmentModel,
    phi: f64,
    phidot: f64,
    phiddot: f64,
    out: &mut [f64],
) {
    let (d, v, a) = offset(&load.coupling, phi, phidot, phiddot);
    for &r in &load.rows {
        let mut f = 0.0;
        for j in 0..4 {
            f += load.k_b[(r, j)] * d[j];
            if model == MisalignmentModel::Constraint {
                f +=
                    (load.c_b[(r, j)] + phidot * load.g_b[(r, j)]) * v[j] + load.m_b[(r, j)] * a[j];
            }
        }
        out[r] -= f;
    }
}

/// Overwrite `out` (length n_dof) with the total coupling-misalignment load of the model, using
/// the model's [`MisalignmentModel`]. No allocation; meant to be called every time step.
pub fn coupling_loads(asm: &Assembled, phi: f64, phidot: f64, phiddot: f64, out: &mut [f64]) {
    assert_eq!(
        out.len(),
        asm.n_dof,
        "coupling load buffer has the wrong length"
    );
    out.fill(0.0);
    for load in &asm.couplings {
        add_coupling_load(load, asm.spec.misalignment_model, phi, phidot, phiddot, out);
    }
}

/// The coupling loads of a model in compact form for the per-step evaluation: for every coupling
/// its rows and, per row, the 16 coefficients of `K_b`, `C_b`, `G_b`, `M_b` (row r, columns 0..4).
/// [`CouplingLoadTable::add`] gives the numbers of [`coupling_loads`] to rounding (the phases
/// enter as rotations of (sin phi, cos phi)) without the matrix indexing.
#[derive(Debug, Clone)]
pub struct CouplingLoadTable {
    model: MisalignmentModel,
    /// per coupling: the coupling, (sin, cos) of its radial and angular phases, its rows
    couplings: Vec<TableCoupling>,
}

/// A coupling, (sin, cos) of its radial and angular phases, its rows.
type TableCoupling = (RigidCoupling, [(f64, f64); 2], Vec<TableRow>);

/// A global row and its coefficients `[K_b, C_b, G_b, M_b][r, 0..4]`.
type TableRow = (usize, [[f64; 4]; 4]);

impl CouplingLoadTable {
    pub fn new(asm: &Assembled) -> Self {
        let couplings = asm
            .couplings
            .iter()
            .map(|load| {
                let rows = load
                    .rows
                    .iter()
                    .map(|&r| {
                        let row = |m: &faer::Mat<f64>| [m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]];
                        (
                            r,
                            [
                                row(&load.k_b),
                                row(&load.c_b),
                                row(&load.g_b),
                                row(&load.m_b),
                            ],
                        )
                    })
                    .collect();
                let c = load.coupling;
                (
                    c,
                    [c.radial_phase.sin_cos(), c.angular_phase.sin_cos()],
                    rows,
                )
            })
            .collect();
        CouplingLoadTable {
            model: asm.spec.misalignment_model,
            couplings,
        }
    }

    /// The rows the loads can be nonzero on (with repetitions when couplings share rows).
    pub fn rows(&self) -> Vec<usize> {
        self.couplings
            .iter()
            .flat_map(|(_, _, rows)| rows.iter().map(|r| r.0))
            .collect()
    }

    /// Subtract `K_b d + (C_b + phidot G_b) d' + M_b d''` (constraint model) or `K_b d` of every
    /// coupling from `out` (length n_dof): on a zeroed `out` this is [`coupling_loads`].
    pub fn add(&self, phi: f64, phidot: f64, phiddot: f64, out: &mut [f64]) {
        self.add_sin_cos(phi.sin_cos(), phidot, phiddot, out)
    }

    /// [`CouplingLoadTable::add`] with (sin phi, cos phi) given.
    #[inline]
    pub fn add_sin_cos(&self, sc: (f64, f64), phidot: f64, phiddot: f64, out: &mut [f64]) {
        for (coupling, [pr, pa], rows) in &self.couplings {
            let (d, v, a) =
                offset_from(coupling, rotate(sc, *pr), rotate(sc, *pa), phidot, phiddot);
            for (r, [k, c, g, m]) in rows {
                let mut f = 0.0;
                for j in 0..4 {
                    f += k[j] * d[j];
                    if self.model == MisalignmentModel::Constraint {
                        f += (c[j] + phidot * g[j]) * v[j] + m[j] * a[j];
                    }
                }
                out[*r] -= f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coupling() -> RigidCoupling {
        RigidCoupling {
            radial_offset: 3.0e-6,
            radial_phase: 0.7,
            angular_offset: 2.0e-4,
            angular_phase: -1.1,
            ..Default::default()
        }
    }

    #[test]
    fn sin_cos_recurrence_follows_libm_at_constant_speed() {
        // the shaft angle of a run at 500 rad/s, 256 steps per revolution, 10 s: phi as the clock
        // computes it (w t, t = k dt)
        let (w, dt) = (500.0, 2.0 * std::f64::consts::PI / 500.0 / 256.0);
        let mut rec = SinCosRecurrence::default();
        let (mut worst, mut direct) = (0.0f64, 0usize);
        for k in 0..200_000 {
            let phi = w * (k as f64 * dt);
            let (s, c) = rec.sin_cos(phi);
            direct += (rec.k == 0) as usize;
            let (ws, wc) = phi.sin_cos();
            // the error allowed: a few ulp of 1 plus the angle tolerance
            let err = (s - ws).abs().max((c - wc).abs()) / (f64::EPSILON * phi.abs().max(1.0));
            worst = worst.max(err);
        }
        eprintln!("sin/cos recurrence vs libm over 200000 steps: max error {worst:.2} eps max(|phi|, 1), {direct} direct evaluations");
        assert!(worst <= 8.0, "{worst}");
        // mostly rotations: at least one direct evaluation per REANCHOR_STEPS + 1 calls, more
        // where the rounding of phi leaves the track, but not one in ten
        assert!(
            direct >= 200_000 / (REANCHOR_STEPS as usize + 1),
            "{direct}"
        );
        assert!(direct <= 200_000 / 10, "{direct}");
    }

    #[test]
    fn sin_cos_recurrence_is_libm_off_track() {
        // a speed ramp (the increment grows every step) and steps retried from an earlier angle:
        // every value is libm's sin_cos, bit for bit
        let mut rec = SinCosRecurrence::default();
        let (w0, acc, dt) = (300.0, 6000.0, 5e-5);
        for k in 0..5000 {
            let t = k as f64 * dt;
            let phi = w0 * t + 0.5 * acc * t * t;
            assert_eq!(rec.sin_cos(phi), phi.sin_cos(), "ramp step {k}");
        }
        let (w, dt) = (500.0, 1e-4);
        for k in 0..100 {
            rec.sin_cos(w * (k as f64 * dt));
        }
        for phi in [w * 50.0 * dt, w * 50.5 * dt, -3.0, 0.0, 1e6] {
            assert_eq!(rec.sin_cos(phi), phi.sin_cos(), "jump to {phi}");
        }
    }

    #[test]
    fn offset_matches_spec_formula() {
        let c = coupling();
        let phi = 0.4;
        let (d, _, _) = offset(&c, phi, 0.0, 0.0);
        let du = c.radial_offset * (phi + c.radial_phase).cos();
        let dv = c.radial_offset * (phi + c.radial_phase).sin();
        let dup = -c.angular_offset * (phi + c.angular_phase).sin();
        let dvp = c.angular_offset * (phi + c.angular_phase).cos();
        let want = [du, dv, -dvp, dup];
        for i in 0..4 {
            assert!((d[i] - want[i]).abs() < 1e-18, "{i}");
        }
    }

    #[test]
    fn offset_and_slope_turn_forward_with_the_shaft() {
        // the offset (du, dv) and the slope (du', dv') = (ry, -rx) are vectors fixed in the rotor:
        // their angles grow with phi (from +x towards +y), the slope 90 degrees ahead at equal phases
        let c = RigidCoupling {
            radial_phase: 0.4,
            angular_phase: 0.4,
            ..coupling()
        };
        for phi in [0.0, 0.3, 1.7, 3.0, -2.2] {
            let (d, v, _) = offset(&c, phi, 1.0, 0.0);
            let ang_r = d[1].atan2(d[0]);
            let ang_a = (-d[2]).atan2(d[3]);
            let wrap = |a: f64| {
                (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
            };
            assert!(
                wrap(ang_r - (phi + 0.4)).abs() < 1e-12,
                "offset angle at phi = {phi}"
            );
            assert!(
                wrap(ang_a - (phi + 0.4 + std::f64::consts::FRAC_PI_2)).abs() < 1e-12,
                "slope angle at phi = {phi}"
            );
            // d/dphi of the offset is the offset turned by +90 degrees (counter-clockwise)
            assert!((v[0] + d[1]).abs() < 1e-18 && (v[1] - d[0]).abs() < 1e-18);
        }
    }

    #[test]
    fn derivatives_match_finite_differences_along_a_trajectory() {
        // phi(t) = p0 + w t + alpha t^2 / 2: a speed ramp.
        let c = coupling();
        let (p0, w, alpha) = (0.3, 120.0, 40.0);
        let phi = |t: f64| p0 + w * t + 0.5 * alpha * t * t;
        let t = 0.017;
        let h = 1e-5;
        let (_, v, a) = offset(&c, phi(t), w + alpha * t, alpha);
        let dp = offset(&c, phi(t + h), 0.0, 0.0).0;
        let dm = offset(&c, phi(t - h), 0.0, 0.0).0;
        let d0 = offset(&c, phi(t), 0.0, 0.0).0;
        for i in 0..4 {
            let scale = if i < 2 {
                c.radial_offset
            } else {
                c.angular_offset
            };
            let fv = (dp[i] - dm[i]) / (2.0 * h);
            let fa = (dp[i] - 2.0 * d0[i] + dm[i]) / (h * h);
            assert!(
                (v[i] - fv).abs() < 1e-6 * scale * w,
                "v[{i}]: {} vs {fv}",
                v[i]
            );
            assert!(
                (a[i] - fa).abs() < 1e-4 * scale * w * w,
                "a[{i}]: {} vs {fa}",
                a[i]
            );
        }
    }
}
