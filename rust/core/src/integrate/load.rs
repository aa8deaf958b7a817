//! External time-dependent loads added to the right-hand side of the equation of motion.

/// A time-dependent load added to the right-hand side (e.g. coupling misalignment loads).
pub trait ExternalLoad {
    /// Add the load (N, N m) at time `t` (s), shaft angle `phi` (rad), speed (rad/s) and angular
    /// acceleration (rad/s^2) to `f` (length n_dof; zeroed by the caller). Leaving entries zero
    /// lets the integrator skip them.
    fn add_load(&mut self, t: f64, phi: f64, speed: f64, accel: f64, f: &mut [f64]);

    /// The DOFs on which the load can be nonzero (`None`: any, the default). Declaring them lets
    /// the integrator keep the K_hat^-1 columns of these DOFs only; `add_load` must then leave
    /// every other entry zero.
    fn rows(&self) -> Option<Vec<usize>> {
        None
    }

    /// Add the directional derivative `d/ds f(t + s dir[0], phi + s dir[1], speed + s dir[2],
    /// accel)` at s = 0 to `out` (used by the tangent of the integrator with respect to the speed
    /// and the time scale). The default is a central difference whose step changes the shaft
    /// angle by at most 1e-5 rad and the speed by at most 1e-5 of itself (relative error ~1e-10
    /// for loads smooth on that scale); implement it exactly where the load's form allows.
    fn add_derivative(
        &mut self,
        t: f64,
        phi: f64,
        speed: f64,
        accel: f64,
        dir: [f64; 3],
        out: &mut [f64],
    ) {
        let w = speed.abs().max(1.0);
        let size = (dir[0].abs() * w).max(dir[1].abs()).max(dir[2].abs() / w);
        if size == 0.0 {
            return;
        }
        let h = 1e-5 / size;
        let n = out.len();
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        self.add_load(
            t + h * dir[0],
            phi + h * dir[1],
            speed + h * dir[2],
            accel,
            &mut fp,
        );
        self.add_load(
            t - h * dir[0],
            phi - h * dir[1],
            speed - h * dir[2],
            accel,
            &mut fm,
        );
        for ((o, p), m) in out.iter_mut().zip(&fp).zip(&fm) {
            *o += (p - m) / (2.0 * h);
        }
    }
}

impl<F: FnMut(f64, f64, f64, f64, &mut [f64])> ExternalLoad for F {
    fn add_load(&mut self, t: f64, phi: f64, speed: f64, accel: f64, f: &mut [f64]) {
        self(t, phi, speed, accel, f)
    }
}
