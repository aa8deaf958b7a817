//! Time integration: Newmark average acceleration with Newton iterations condensed onto the
//! nonlinear bearing DOFs.

pub mod newmark;
pub mod profile;
pub mod run;

#[cfg(test)]
pub(crate) mod testutil;
