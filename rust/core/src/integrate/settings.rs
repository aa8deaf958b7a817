//! The stepper's options and what it derives from them and the model's bearings once.

use super::options::NewmarkOptions;

/// The options of a stepper and the per-bearing settings derived from them.
#[derive(Debug, Clone)]
pub(super) struct Settings {
    pub opts: NewmarkOptions,
    /// number of DOFs
    pub n: usize,
    /// bearing DOFs: [x0, y0, x1, y1, ...]
    pub bd: Vec<usize>,
    /// per bearing DOF: the support DOF the bearing state is relative to (None: ground)
    pub bs: Vec<Option<usize>>,
    /// per bearing: (increment tolerance, residual tolerance), m
    pub tol: Vec<(f64, f64)>,
    /// per bearing: the radius of its admissible region, the step limiter's wall (m, may be
    /// infinite: a contact ring)
    pub wall: Vec<f64>,
    /// per bearing: the law's clearance (m; of a film or a ring, and finite also where its
    /// wall is not): the scale of the chord test (no chord steps where it is not finite) and of
    /// the eccentricity ratio in messages
    pub clearance: Vec<f64>,
    /// the bearings with a contact, whose onset a step must resolve
    pub contacts: Vec<usize>,
    /// the tolerance of the speed-difference passes, m
    pub speed_tol: f64,
}
