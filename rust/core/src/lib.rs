//! mrrotor-core: the physics of nonlinear rotordynamics, in pure Rust.
//!
//! * [`model`]: the model description (what a user writes in a model file), its validation and
//!   numbering.
//! * [`options`]: run options (speed profiles, simulation and steady-state settings), validated.
//! * [`fe`]: Timoshenko beam elements, disks, couplings and global assembly.
//! * [`bearing`]: bearing force laws (linear, short journal bearing, MR squeeze film) and their
//!   analytic Jacobians, behind one trait.
//! * [`misalignment`] (= `fe::misalignment`): the prescribed relative motion at a rigid coupling
//!   and its loads.
//! * [`integrate`]: Newmark time integration with Newton iterations on the bearing DOFs.
//! * [`analysis`]: static equilibrium, linearisation and post-processing of responses.
//! * [`reference`]: the paper's reference rotors (Table 1, Table 2) and the uniform shaft, with
//!   the start states and specs the benches, examples and tests share.
//! * [`linalg`]: sparse storage, band orderings and band factorizations of the linear part.
//!
//! Units are SI throughout. DOF convention (Friswell et al. 2010, ch. 5): every node has the four
//! DOFs `[x, y, rx, ry]` in this order, where `rx` is the rotation about the x axis and `ry` the
//! rotation about the y axis (right-hand rule), so that for small slopes `ry = du/dz` and
//! `rx = -dv/dz`.

// Every unsafe operation in an explicit block with its `// SAFETY:` justification (the
// AVX2 / AVX-512 kernels; see `simd`).
#![deny(
    unsafe_op_in_unsafe_fn,
    clippy::undocumented_unsafe_blocks,
    clippy::missing_safety_doc
)]

pub mod analysis;
pub mod bearing;
pub mod error;
pub mod fe;
pub mod integrate;
pub mod linalg;
pub mod model;
pub mod options;
pub mod reference;
pub(crate) mod simd;

/// The coupling force law lives with the assembly ([`fe::misalignment`]); this path stays.
pub use fe::misalignment;

pub use error::{Error, Result};
