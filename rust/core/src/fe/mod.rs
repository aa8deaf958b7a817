//! Finite-element rotor: Timoshenko beam element, lumped disks and couplings, global assembly.

pub mod assemble;
pub mod beam;
pub mod disk;
pub mod misalignment;

pub use assemble::{assemble, Assembled, CouplingLoad, NonlinearBearing, Unbalance};

#[cfg(test)]
mod tests;
