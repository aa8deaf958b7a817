//! Analyses built on the model: static equilibrium and linearisation, steady responses, periodic
//! orbits and their stability, responses post-processing.

pub mod continuation;
pub mod eigen;
pub mod equilibrium;
pub mod periodic;
pub mod section;
pub mod spectrum;
pub mod steady;
