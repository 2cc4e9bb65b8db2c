//! The library's errors as a Python exception: `StickyFeetError`, whose message is the one line
//! the command line prints (file, line, what is wrong, what to do), and whose attributes
//! `file`, `line` and `column` say where, when the error has a place.

use pyo3::prelude::*;
use sticky_feet::base::error::Error;

pyo3::create_exception!(
    sticky_feet,
    StickyFeetError,
    pyo3::exceptions::PyException,
    "An error the library reports: bad input (a scenario, creature or checkpoint that cannot be \
     used), a file that cannot be read or written, a contradictory request, or a world whose \
     numbers blew up. `str(e)` is the command line's one-line message; `e.file`, `e.line` and \
     `e.column` say where (None when unknown)."
);

/// `e` as a `StickyFeetError`.
pub fn to_py(e: Error) -> PyErr {
    let message = e.to_string();
    let (file, position) = match &e {
        Error::Input { file, position, .. } => (Some(file.clone()), *position),
        Error::Io { path, .. } => (Some(path.clone()), None),
        Error::Unstable { file, .. } => (Some(file.clone()), None),
        Error::Usage(_) => (None, None),
    };
    Python::attach(|py| {
        let err = StickyFeetError::new_err(message);
        let value = err.value(py);
        let file = file.map(|f| f.display().to_string());
        // Setting attributes on a fresh exception object does not fail; if it did, the message
        // alone would still be raised.
        let _ = value.setattr("file", file);
        let _ = value.setattr("line", position.map(|p| p.0));
        let _ = value.setattr("column", position.map(|p| p.1));
        err
    })
}

/// A `StickyFeetError` with `message` and no place.
pub fn usage(message: impl Into<String>) -> PyErr {
    to_py(Error::Usage(message.into()))
}
