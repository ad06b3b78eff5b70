//! kobuchi from Python: the native module `kobuchi._native`. A thin shell over the
//! library — it parses Python arguments, calls `kobuchi::problem`, `exact`, `policy`,
//! `report`, `compare` and `export`, and converts the results (numpy arrays, the
//! reports' JSON). Nothing of `kobuchi::cli` is used (docs/python.md).

mod arrays;
mod errors;
mod evaluate;
mod gym;
mod problem;
mod results;

use pyo3::prelude::*;

/// The native module; `kobuchi/__init__.py` re-exports it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("KobuchiError", py.get_type::<errors::KobuchiError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<results::CheckResult>()?;
    m.add_class::<results::Policy>()?;
    m.add_class::<results::Report>()?;
    m.add_class::<evaluate::EvaluationResult>()?;
    m.add_class::<gym::Shield>()?;
    m.add_class::<gym::BatchSim>()?;
    m.add_function(wrap_pyfunction!(problem::_load_problem, m)?)?;
    m.add_function(wrap_pyfunction!(problem::_arrays_problem, m)?)?;
    Ok(())
}
