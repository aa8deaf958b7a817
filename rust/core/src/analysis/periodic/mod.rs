//! Periodic orbits by shooting, their Floquet multipliers, and the linear stability of the
//! static equilibrium.
//!
//! * [`map`]: the period map x(0) -> x(T) of the integrator (N steps of T / N), its monodromy
//!   matrix (the product of the step tangents, propagated as one batch) and its derivatives with
//!   respect to the period and the speed; [`map::map_parameter_derivative`] differentiates it
//!   with respect to any model parameter by central differences.
//! * [`shooting`]: Newton's method on `P(x) - x = 0` for forced orbits (T = k 2 pi / speed) and
//!   autonomous orbits (T unknown, with a phase condition): [`periodic_orbit`].
//! * [`floquet`]: the multipliers, stability and the way it is lost (fold, period doubling,
//!   Neimark-Sacker), the trivial multiplier of autonomous orbits excluded.
//! * [`linearized`]: the eigenvalues of the system linearized at the static equilibrium, and a
//!   limit-cycle start from the critical eigenvector.
//!
//! # The state vector
//! The state of an orbit is the integrator's map state at the start of the period (time t0,
//! shaft angle phi0): `x = (q, v)`, the displacements (m, rad) and velocities (m/s, rad/s) of all
//! DOFs in the model's order (`[x, y, rx, ry]` per node), 2n values. The acceleration follows from
//! the equation of motion. With the generalized-alpha scheme (`rho_inf < 1`) the algorithmic
//! acceleration is part of the state: `x = (q, v, a)`, 3n values.
//!
//! ```text
//! let opts = ShootingOptions { steps_per_period: 256, ..Default::default() };
//! let orbit = periodic_orbit(&asm, 300.0, &Period::Forced { revolutions: 1 }, &guess, &opts)?;
//! orbit.floquet.stable; orbit.floquet.critical; orbit.period; orbit.x0;
//! ```

pub mod floquet;
pub mod linearized;
pub mod map;
pub mod shooting;

#[cfg(test)]
pub(crate) mod tests;

pub use floquet::{Critical, Crossing, Floquet};
pub use linearized::{linear_stability, LimitCycleGuess, LinearStability};
pub use map::{
    map_parameter_derivative, Interrupt, MapParameter, MapTangent, PeriodMap, Trajectory,
};
pub use shooting::{
    periodic_orbit, periodic_orbit_interruptible, shoot, Period, PeriodicOrbit, PhaseCondition,
    ShootingError, ShootingOptions,
};
