//! Python bindings of parasym (module `parasym._native`, re-exported by the `parasym` Python
//! package in `python/parasym`): datasets from numpy arrays, pandas frames and files; learning
//! with the GIL released; planning; PPDDL; `solve`; and the domains stepped from Python
//! (wrapped as Gymnasium environments by `parasym.envs`).
//!
//! Built with maturin (`maturin develop` in this folder turns on the `extension-module`
//! feature); without that feature a plain `cargo test` links libpython as usual.
//! Every Rust error is mapped to a typed Python exception ([`errors`]); none panics across
//! the boundary.
#![deny(missing_docs)]

pub mod dataset;
pub mod env;
pub mod errors;
pub mod exploration;
pub mod model;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<dataset::Manifest>()?;
    m.add_class::<dataset::Dataset>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Plan>()?;
    m.add_class::<model::PlanStep>()?;
    m.add_class::<env::NativeEnv>()?;
    m.add_class::<exploration::Exploration>()?;
    m.add_function(wrap_pyfunction!(dataset::read_csv, m)?)?;
    m.add_function(wrap_pyfunction!(dataset::read_msgpack, m)?)?;
    m.add_function(wrap_pyfunction!(model::learn, m)?)?;
    m.add_function(wrap_pyfunction!(model::solve, m)?)?;
    m.add_function(wrap_pyfunction!(exploration::explore, m)?)?;
    m.add("ParasymError", py.get_type::<errors::ParasymError>())?;
    m.add("DatasetError", py.get_type::<errors::DatasetError>())?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("GoalError", py.get_type::<errors::GoalError>())?;
    m.add("PlanError", py.get_type::<errors::PlanError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
