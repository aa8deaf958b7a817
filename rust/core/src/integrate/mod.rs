//! Time integration: Newmark's average acceleration (beta = 1/4, gamma = 1/2), or the
//! generalized-alpha method, with a true Newton iteration condensed onto the nonlinear bearing
//! DOFs, for
//!
//! ```text
//! M q'' + (speed G + C) q' + K q = F_b(q, q') + W + F_unb(t) + F_ext(t)
//! ```
//!
//! # Algorithm
//! Per (speed_f, dt) the effective matrix `K_hat = a0 M + a1 (speed_f G + C) + K` (a0 = 1/(beta
//! dt^2), a1 = gamma/(beta dt)) is LU-factorized once (partial pivoting: G makes it
//! unsymmetric) and the solution operators are stored as dense matrices, so that a step costs
//! matrix-vector products only and never allocates:
//!
//! * `q_lin = K_hat^-1 M s_n + K_hat^-1 D t_n + K_hat^-1 W + sum_u K_hat^-1 (e_x f_x + e_y f_y) + K_hat^-1 F_ext`
//!   with `s_n = a0 q_n + a2 v_n + a3 a_n` and `t_n = a1 q_n + a4 v_n + a5 a_n` (the Newmark
//!   right-hand side `M s_n + D t_n`: two n x n products per step). The load terms use
//!   precomputed columns: only those of the DOFs an external load declares
//!   ([`load::ExternalLoad::rows`]), otherwise F_ext columns are skipped where the load is zero;
//! * `Z = K_hat^-1 P_B` (n x nb) and `S = Z_BB` (nb x nb): the response to the bearing forces.
//!
//! On the bearing DOFs the Newton iteration solves `r(q_B) = q_B - q_lin_B - S F_b(q_B, v_B) = 0`
//! with `v_B = a1 (q_B - q_n,B) - a4 v_n,B - a5 a_n,B` and Jacobian `I - S (dF/dq + a1 dF/dv)`.
//! The guess is `q_lin_B + S (2 F_b,n - F_b,n-1)` (exact if the bearing forces change linearly;
//! `q_lin_B + S F_b,n` after a change of the step size). Converged when,
//! for every bearing, `|dq| <= newton_rel_tol c` and `|r| <= residual_rel_tol c` (or the increment
//! has reached the rounding level of the position, where the residual cannot fall further) (max norm, c the
//! clearance); the accepted state is `q_B + dq` with the force linearised to it, which keeps
//! `q = q_lin + Z F_b` consistent to O(dq^2). Newton iterates are kept inside
//! `max_eccentricity_ratio` of the clearance by shortening the step.
//!
//! # Speed changes
//! The speed enters only the damping-like term. With a factorization at speed_f and the true
//! speed w at t_{n+1}, the exact equation has the extra term `(w - speed_f) G v_{n+1}`, moved to
//! the right-hand side and iterated to the tolerance (a fixed point whose contraction is about
//! `|w - speed_f| dt/2 |M^-1 G|`, i.e. ~1e-5: one or two passes). The result is therefore the exact
//! Newmark solution at the true speed whatever the refactorization policy: the policy
//! ([`options::Refactorization`]) only trades factorizations against extra passes.
//!
//! # Failures
//! A step whose Newton iteration fails (no convergence in `max_iter`, a bearing error at an
//! iterate, non-finite values) is retried as two half steps, recursively up to `max_halvings`
//! times (factorizations at dt/2^k are cached). If that fails the step returns a
//! [`error::StepError`] naming the time, the kind of failure, the bearing and its state (a run
//! stops with [`crate::Error::SimulationFailed`]); the response computed so far is always returned in
//! [`response::Outcome`].
//!
//! # Generalized alpha
//! With `rho_inf < 1` ([`options::NewmarkOptions::rho_inf`]) the scheme is the generalized-alpha
//! method of Chung & Hulbert (1993) in the form of Arnold & Bruls (2007, Multibody Syst. Dyn. 18):
//! the equation of motion holds at t_{n+1} with the physical acceleration qdd, and the Newmark
//! updates use an algorithmic acceleration a with `(1 - am) a_{n+1} + am a_n = (1 - af)
//! qdd_{n+1} + af qdd_n` (a_0 = qdd_0). The step is the same condensed Newton solve with
//! `K_hat = cm a0 M + a1 D + K` (cm = (1 - am)/(1 - af)) and `s_n` extended by the acceleration
//! average. It is second-order accurate and its amplification matrix has the spectral radius
//! `rho_inf` as w dt -> infinity: use it (e.g. 0.8-0.9) when light nodes next to stiff films give
//! modes far above the frequencies of interest that average acceleration keeps undamped (their
//! high-frequency ringing then shows in bearing forces and Poincare sections). For rho_inf = 1 it
//! is exactly average acceleration.
//!
//! # Layout
//! [`stepper::Stepper`] takes one step at a time (state, step size and the tangent of the step:
//! [`tangent`]); [`run::Simulator`] records runs of fixed steps with it. The stepper is made of
//! separate parts: `settings` (the options and the per-bearing tolerances derived from them),
//! `operators` (the scheme, the factorization levels of [`level`], the band model, the mass
//! solver), `state` (the committed state and the candidate of a step), `workspace` (every buffer
//! of a step) and the bearings in batches ([`crate::bearing::batch`]: a new bearing kind brings
//! its own batch through [`stepper::Stepper::with_bearing_batch`] and touches no code here).
//! `step` takes a step attempt (predictor, Newton iteration, speed passes, updates) and halves a
//! failed one; `newton` is the condensed Newton iteration; `kernels` the dense kernels; `fail`
//! why an attempt failed. Files depend one way: `stepper` <- `step`, `tangent`, `run`;
//! `step` -> `newton` -> `level` -> `banded` -> `scheme`.

mod banded;
pub mod current;
pub mod error;
mod fail;
mod kernels;
pub mod level;
pub mod load;
pub mod newmark;
mod newton;
mod operators;
pub mod options;
pub mod profile;
pub mod response;
pub mod run;
mod scheme;
mod settings;
mod state;
mod step;
pub mod stepper;
pub mod tangent;
mod workspace;

pub use current::CurrentSchedule;
pub use error::{StepError, StepErrorKind};
pub use options::{LinearAlgebra, NewmarkOptions, RecordOptions, Refactorization, CHORD_INCREMENT};
pub use response::{InitialState, Outcome, Response, State, Stats};
pub use run::{simulate, Simulator};
pub use stepper::{StepInfo, Stepper};
pub use tangent::{Parameter, TangentBatch};

#[cfg(test)]
mod tests;
#[cfg(test)]
pub(crate) mod testutil;
