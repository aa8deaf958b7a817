//! The JSON Schema of the model, derived from the core's spec types (the one source that the
//! Python model classes are checked against).

use pyo3::prelude::*;

/// JSON Schema (draft 2020-12) of the model (`RotorSpec`), as JSON text.
#[pyfunction]
pub fn model_schema() -> String {
    mrrotor_core::model::model_schema()
}
