//! Lumped rigid disk (and coupling) mass, inertia and gyroscopic matrices at one node.
//!
//! Node DOFs `[x, y, rx, ry]`. A rigid body spinning at `speed` about z with polar inertia `Ip`
//! and diametral inertia `Id`, tilted by small rotations `(rx, ry)`, obeys (angular momentum
//! balance) `Id rx'' + speed Ip ry' = Mx`, `Id ry'' - speed Ip rx' = My`, hence
//! `G[rx, ry] = Ip`, `G[ry, rx] = -Ip`. This is the same sign as the beam element's gyroscopic
//! matrix ([`super::beam::gyroscopic`]); with it the forward whirl frequency rises with speed.

use nalgebra::SMatrix;

/// 4 x 4 node matrix.
pub type Matrix4 = SMatrix<f64, 4, 4>;

/// Lumped mass matrix diag(m, m, Id, Id): mass in kg, diametral inertia in kg m^2.
pub fn mass(mass: f64, diametral_inertia: f64) -> Matrix4 {
    Matrix4::from_diagonal(&nalgebra::Vector4::new(
        mass,
        mass,
        diametral_inertia,
        diametral_inertia,
    ))
}

/// Gyroscopic matrix from the polar inertia Ip (kg m^2); multiplied by the speed (rad/s).
pub fn gyroscopic(polar_inertia: f64) -> Matrix4 {
    let mut g = Matrix4::zeros();
    g[(2, 3)] = polar_inertia;
    g[(3, 2)] = -polar_inertia;
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rigid disk on isotropic rotational springs k: the whirl frequencies satisfy
    /// `Id w^2 -/+ Ip speed w - k = 0` (forward: minus sign), from the 2-DOF model built here.
    #[test]
    fn disk_whirl_frequencies_match_analytic() {
        let (id, ip, k, speed) = (0.1, 0.2, 1.0e4, 150.0);
        let m = mass(1.0, id);
        let g = gyroscopic(ip);
        // State-space on (rx, ry): [0 I; -M^-1 K  -M^-1 speed G].
        let a = nalgebra::Matrix4::new(
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            -k / m[(2, 2)],
            0.0,
            -speed * g[(2, 2)] / id,
            -speed * g[(2, 3)] / id, //
            0.0,
            -k / m[(3, 3)],
            -speed * g[(3, 2)] / id,
            -speed * g[(3, 3)] / id,
        );
        let mut w: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|z| z.im)
            .filter(|w| *w > 0.0)
            .collect();
        w.sort_by(f64::total_cmp);
        let disc = (ip * speed).powi(2) + 4.0 * id * k;
        let fwd = (ip * speed + disc.sqrt()) / (2.0 * id);
        let bwd = (-ip * speed + disc.sqrt()) / (2.0 * id);
        assert_eq!(w.len(), 2);
        assert!((w[0] - bwd).abs() < 1e-9 * bwd, "{} vs {bwd}", w[0]);
        assert!((w[1] - fwd).abs() < 1e-9 * fwd, "{} vs {fwd}", w[1]);

        // The mode at the higher frequency is forward: the spin-axis tip (ry, -rx) turns from
        // +x towards +y, like the shaft. Forward trial motion ry = cos wt, rx = -sin wt must
        // satisfy the equations of the state matrix at w = fwd.
        let (t, wf) = (0.0123, fwd);
        let (rx, ry) = (-(wf * t).sin(), (wf * t).cos());
        let (vrx, vry) = (-wf * (wf * t).cos(), -wf * (wf * t).sin());
        let (arx, ary) = (wf * wf * (wf * t).sin(), -wf * wf * (wf * t).cos());
        let rhs = a * nalgebra::Vector4::new(rx, ry, vrx, vry);
        assert!((rhs[2] - arx).abs() < 1e-9 * wf * wf);
        assert!((rhs[3] - ary).abs() < 1e-9 * wf * wf);
    }
}
