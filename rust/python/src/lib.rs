//! `mrrotor._core`: the thin pyo3 binding of mrrotor-core, one module per domain.
//!
//! Each function extracts its arguments (the `model_dump()` of the model classes and plain
//! dicts of options, deserialized with pythonize into the core's serde types with the path of a
//! bad field), releases the GIL around the computation, and maps every core error onto a class
//! of `mrrotor.errors` with its fields ([`errors`]). Results are typed, frozen classes
//! ([`results`]) where they have been converted, dicts otherwise. This file only registers.

use numpy::PyArray1;
use pyo3::prelude::*;

mod bearings;
mod continuation;
mod errors;
mod linear;
mod magnetic;
mod model;
mod periodic;
mod progress;
mod results;
mod schema;
mod simulate;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: its first use runs Python code, and a Ctrl-C pending then (at the
    // start of a long call) would become a panic inside the conversion instead of an interrupt.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<model::CoreRotor>()?;
    m.add_class::<model::Matrices>()?;
    m.add_class::<model::MatricesCoo>()?;
    m.add_class::<simulate::Run>()?;
    m.add_class::<simulate::SteadyPoint>()?;
    m.add_class::<periodic::Orbit>()?;
    m.add_class::<simulate::StepStats>()?;
    m.add_class::<linear::Spectrum>()?;
    m.add_class::<linear::EquilibriumStability>()?;
    m.add_class::<bearings::TableCacheStats>()?;
    m.add_class::<bearings::ContactStates>()?;
    m.add_class::<continuation::ContinuationRun>()?;
    m.add_class::<continuation::ContinuationBranch>()?;
    m.add_class::<continuation::ContinuationSpecial>()?;
    m.add_class::<continuation::ContinuationUnresolved>()?;
    m.add_function(wrap_pyfunction!(model::validate, m)?)?;
    m.add_function(wrap_pyfunction!(model::model_warnings, m)?)?;
    m.add_function(wrap_pyfunction!(model::topology, m)?)?;
    m.add_function(wrap_pyfunction!(bearings::bearing_eval, m)?)?;
    m.add_function(wrap_pyfunction!(bearings::contact_state, m)?)?;
    m.add_function(wrap_pyfunction!(bearings::bearing_pressure, m)?)?;
    m.add_function(wrap_pyfunction!(bearings::table_cache_stats, m)?)?;
    m.add_function(wrap_pyfunction!(magnetic::magnetic_force, m)?)?;
    m.add_function(wrap_pyfunction!(magnetic::magnetic_linearization, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::steady_points, m)?)?;
    m.add_function(wrap_pyfunction!(periodic::periodic_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(linear::linear_stability, m)?)?;
    m.add_function(wrap_pyfunction!(linear::pencil_eigen, m)?)?;
    m.add_function(wrap_pyfunction!(continuation::continuation, m)?)?;
    m.add_function(wrap_pyfunction!(schema::model_schema, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "SUGGESTED_RHO_INF",
        mrrotor_core::analysis::continuation::engine::SUGGESTED_RHO_INF,
    )?;
    Ok(())
}
