//! # fjm-py
//!
//! The Python module `fjm` (its compiled part, `fjm._fjm`): thin pyo3 glue over the public
//! APIs of `fjm-urdf`, `fjm-dynamics`, `fjm-plant`, `fjm-control` and `fjm-sim`, numpy arrays
//! in and out. Built by maturin (`pip install ./crates/fjm-py`); the API is documented in
//! `docs/python.md`, the pure-Python layer (results, MATLAB files) lives in `python/fjm/`.
//!
//! Every error is a Python exception of the hierarchy below with the CLI's one-line message;
//! wrong shapes are `ValueError`s. Batched calls run with the GIL released.

#![warn(missing_docs)]

use pyo3::prelude::*;

mod arrays;
mod control;
mod errors;
mod plant;
mod robot;
mod run;
mod user_controller;

/// The module `fjm._fjm`.
#[pymodule]
fn _fjm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("UrdfError", py.get_type::<errors::UrdfError>())?;
    m.add("DriveFileError", py.get_type::<errors::DriveFileError>())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("PrecheckError", py.get_type::<errors::PrecheckError>())?;
    m.add("ControllerError", py.get_type::<errors::ControllerError>())?;
    m.add("DivergedError", py.get_type::<errors::DivergedError>())?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<plant::Plant>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<run::RunData>()?;
    m.add_function(wrap_pyfunction!(run::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run::sweep_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(set_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_threads, m)?)?;
    Ok(())
}

/// Sets the most threads one batched call splits its rows over (at least 1; the default is
/// ``FJM_THREADS`` or one per core). Batches under 64 rows per thread use fewer threads.
#[pyfunction]
fn set_threads(n: usize) -> PyResult<()> {
    arrays::set_threads(n)
}

/// The most threads one batched call uses (see ``set_threads``).
#[pyfunction]
fn get_threads() -> usize {
    arrays::threads()
}
