//! kobuchi's errors as Python exceptions: bad input (located or not) is
//! `kobuchi.InputError(ValueError)` with `.file`, `.line`, `.column`, `.message`; an
//! unreadable file is `OSError`; anything else `kobuchi.KobuchiError(RuntimeError)`.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    kobuchi,
    KobuchiError,
    PyRuntimeError,
    "A failure of kobuchi that is not bad input (the CLI's exit code 1)."
);
pyo3::create_exception!(
    kobuchi,
    InputError,
    PyValueError,
    "Bad input: `str()` is the rendered diagnostic; `.file`, `.line`, `.column` (1-based; None when unlocated) and `.message` locate it."
);

/// An `InputError` with its location attributes.
pub fn input_error(
    py: Python<'_>,
    rendered: String,
    file: Option<String>,
    line_col: Option<(usize, usize)>,
    message: String,
) -> PyErr {
    let err = InputError::new_err(rendered);
    let v = err.value(py);
    let (line, column) = match line_col {
        Some((l, c)) => (Some(l), Some(c)),
        None => (None, None),
    };
    // Setting attributes on a fresh exception object cannot fail but for memory.
    let _ = v.setattr("file", file);
    let _ = v.setattr("line", line);
    let _ = v.setattr("column", column);
    let _ = v.setattr("message", message);
    err
}

/// An unlocated `InputError`.
pub fn bad_input(py: Python<'_>, message: impl Into<String>) -> PyErr {
    let m = message.into();
    input_error(py, m.clone(), None, None, m)
}

/// The library's error as the Python exception of its kind.
pub fn to_py(py: Python<'_>, e: kobuchi::Error) -> PyErr {
    match e {
        kobuchi::Error::Diagnostic(d) => {
            let (l, c) = d.line_col();
            input_error(
                py,
                d.to_string(),
                Some(d.source_name.clone()),
                Some((l, c)),
                d.message.clone(),
            )
        }
        kobuchi::Error::Input(m) => bad_input(py, m),
        kobuchi::Error::Io { path, source, .. } => {
            let errno = source.raw_os_error().unwrap_or(0);
            PyOSError::new_err((errno, source.to_string(), path))
        }
        kobuchi::Error::Failed(m) => KobuchiError::new_err(m),
    }
}

/// `r` with its error converted.
pub fn lift<T>(py: Python<'_>, r: kobuchi::Result<T>) -> PyResult<T> {
    r.map_err(|e| to_py(py, e))
}

/// A `ValueError` is what wrong argument values raise (not an input file's error).
#[allow(dead_code)]
pub fn value_error(m: impl Into<String>) -> PyErr {
    PyValueError::new_err(m.into())
}
