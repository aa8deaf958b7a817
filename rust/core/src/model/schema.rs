//! The JSON Schema of the model, derived from the spec types: the one description of the model
//! file that the Python model is checked against.

use super::RotorSpec;

/// The JSON Schema (draft 2020-12) of a [`RotorSpec`], as JSON text.
pub fn model_schema() -> String {
    let schema = schemars::schema_for!(RotorSpec);
    serde_json::to_string_pretty(&schema).expect("a schema serializes")
}
