//! numpy conversions: read-only arrays borrowed from Rust data a Python object owns,
//! arrays moved out of Rust vectors, and a report's JSON as Python objects.

use numpy::{Element, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Clears the array's WRITEABLE flag.
pub fn readonly<'py, T: Element>(a: Bound<'py, PyArray1<T>>) -> PyResult<Bound<'py, PyArray1<T>>> {
    let kw = PyDict::new(a.py());
    kw.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kw))?;
    Ok(a)
}

/// A read-only array over `data`, which `owner` keeps alive and never changes.
///
/// # Safety
/// `data` must be owned (directly or through an `Arc`) by `owner` and never be
/// mutated or reallocated while `owner` lives.
pub unsafe fn borrowed<'py, T: Element>(
    data: &[T],
    owner: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let view = numpy::ndarray::ArrayView1::from(data);
    // SAFETY: per this function's contract.
    readonly(unsafe { PyArray1::borrow_from_array(&view, owner) })
}

/// A read-only array that owns `v` (no copy).
pub fn owned<T: Element>(py: Python<'_>, v: Vec<T>) -> PyResult<Py<PyArray1<T>>> {
    Ok(readonly(PyArray1::from_vec(py, v))?.unbind())
}

/// `json` (a report) as Python objects.
pub fn json_to_py<'py>(py: Python<'py>, json: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (json,))
}

/// `name` looked up in a report's top-level JSON fields (attribute access on results).
pub fn report_attr<'py>(py: Python<'py>, json: &str, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let d = json_to_py(py, json)?;
    match d.get_item(name) {
        Ok(v) => Ok(v),
        Err(_) => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "the report has no field `{name}`"
        ))),
    }
}
