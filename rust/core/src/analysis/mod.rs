//! Analyses built on the model: static equilibrium and linearisation, responses post-processing.

pub mod equilibrium;
pub mod section;
pub mod steady;
