//! glint's errors as Python exceptions, chosen by the core error's kind
//! ([`glint::ErrorKind`]), never by its message text.
//!
//! | core error kind | Python exception |
//! | --- | --- |
//! | `NotFound` | `FileNotFoundError` |
//! | `Io` | `OSError` |
//! | `Syntax`, `InvalidValue` | `glint.SceneError` (a `ValueError`) |
//! | `Limit` | `MemoryError` |

use glint::ErrorKind;
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyMemoryError, PyOSError, PyValueError};
use pyo3::PyErr;

create_exception!(
    glint,
    SceneError,
    PyValueError,
    "A scene, scene file, mesh file or value that glint cannot use. The message is one line naming the file, line and field."
);

/// The Python exception of a core error; the message is the core's one line.
pub fn to_py_err(err: glint::Error) -> PyErr {
    let message = err.to_string();
    match err.kind() {
        ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        ErrorKind::Io => PyOSError::new_err(message),
        ErrorKind::Syntax | ErrorKind::InvalidValue => SceneError::new_err(message),
        ErrorKind::Limit => PyMemoryError::new_err(message),
    }
}
