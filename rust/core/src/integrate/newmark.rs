//! The integrator's public names under their historical path (`integrate::newmark::*`).

pub use super::level::{Scheme, BETA, GAMMA};
pub use super::load::ExternalLoad;
pub use super::options::{NewmarkOptions, RecordOptions, Refactorization};
pub use super::response::{InitialState, Outcome, Response, State, Stats};
pub use super::run::Simulator;
