//! The state of a stepper: the committed state, the candidate of the step being taken and
//! the bearing forces of both; the record of an accepted substep for its tangent.

/// The committed state x = [q | v | a] (generalized alpha: [q | v | a | qdd], a the algorithmic
/// acceleration, qdd the physical one) at time t, and the candidate x_new of a step attempt.
#[derive(Debug, Clone)]
pub(super) struct StepState {
    /// time, s
    pub t: f64,
    /// shaft angle at t, rad
    pub phi: f64,
    pub x: Vec<f64>,
    pub x_new: Vec<f64>,
    /// bearing forces at x and at x_new
    pub fb: Vec<f64>,
    pub fb_new: Vec<f64>,
    /// bearing forces of the state before x and the size of the step between them (NaN: none)
    pub fb_prev: Vec<f64>,
    pub prev_dt: f64,
    /// per bearing: the coil current of the step being taken, A (the nominal one without a
    /// schedule)
    pub cur: Vec<f64>,
}

impl StepState {
    /// At rest at t = 0: `nx` state values for `n` DOFs, `nb` bearing DOFs, the currents `cur`.
    pub fn new(nx: usize, nb: usize, cur: Vec<f64>) -> Self {
        StepState {
            t: 0.0,
            phi: 0.0,
            x: vec![0.0; nx],
            x_new: vec![0.0; nx],
            fb: vec![0.0; nb],
            fb_new: vec![0.0; nb],
            fb_prev: vec![0.0; nb],
            prev_dt: f64::NAN,
            cur,
        }
    }

    /// Make the candidate the committed state after a step of nominal size `h` to `t` (shaft
    /// angle `phi`).
    #[inline]
    pub fn commit(&mut self, h: f64, t: f64, phi: f64) {
        std::mem::swap(&mut self.x, &mut self.x_new);
        std::mem::swap(&mut self.fb_prev, &mut self.fb);
        std::mem::swap(&mut self.fb, &mut self.fb_new);
        self.prev_dt = h;
        self.t = t;
        self.phi = phi;
    }
}

/// What the tangent of one accepted substep needs.
#[derive(Debug, Clone, Default)]
pub(super) struct SubstepRecord {
    pub set: usize,
    pub depth: usize,
    pub t_from: f64,
    pub t_to: f64,
    /// state before and after ([q | v | a] or [q | v | a | qdd])
    pub x0: Vec<f64>,
    pub x1: Vec<f64>,
    /// bearing Jacobians at the converged iterate: dF/dq + a1 dF/dv and dF/dv
    pub jq: Vec<[[f64; 2]; 2]>,
    pub jv: Vec<[[f64; 2]; 2]>,
}
