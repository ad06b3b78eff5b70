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

fn as_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    what: &str,
    kinds: &str,
    dtype: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    let ndim: usize = a.getattr("ndim")?.extract()?;
    if ndim != 1 || !kinds.contains(kind.as_str()) {
        return Err(crate::errors::bad_input(
            py,
            format!(
                "{what}: expected a 1-D array of {dtype}; got a {ndim}-D array of dtype kind `{kind}`"
            ),
        ));
    }
    np.call_method1("ascontiguousarray", (a, dtype))
}

/// A 1-D integer array as non-negative indices (negative entries are an error naming one).
pub fn indices(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<u64>> {
    let a = as_array(py, obj, what, "iu", "int64")?;
    let a: numpy::PyReadonlyArray1<i64> = a.extract()?;
    let s = a
        .as_slice()
        .map_err(|e| crate::errors::bad_input(py, format!("{what}: {e}")))?;
    if let Some(i) = s.iter().position(|&x| x < 0) {
        return Err(crate::errors::bad_input(
            py,
            format!("{what}[{i}] = {} is negative", s[i]),
        ));
    }
    Ok(s.iter().map(|&x| x as u64).collect())
}

/// [`indices`] below 2³².
pub fn indices32(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<u32>> {
    let v = indices(py, obj, what)?;
    if let Some(i) = v.iter().position(|&x| x > u32::MAX as u64) {
        return Err(crate::errors::bad_input(
            py,
            format!("{what}[{i}] = {} is too large", v[i]),
        ));
    }
    Ok(v.into_iter().map(|x| x as u32).collect())
}

/// A 1-D float array.
pub fn floats(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let a = as_array(py, obj, what, "fiu", "float64")?;
    let a: numpy::PyReadonlyArray1<f64> = a.extract()?;
    Ok(a.as_slice()
        .map_err(|e| crate::errors::bad_input(py, format!("{what}: {e}")))?
        .to_vec())
}

/// A 1-D bool array.
pub fn bools(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<bool>> {
    let a = as_array(py, obj, what, "b", "bool")?;
    let a: numpy::PyReadonlyArray1<bool> = a.extract()?;
    Ok(a.as_slice()
        .map_err(|e| crate::errors::bad_input(py, format!("{what}: {e}")))?
        .to_vec())
}
