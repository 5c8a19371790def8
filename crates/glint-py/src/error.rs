//! glint's errors as Python exceptions.
//!
//! | core error | Python exception |
//! | --- | --- |
//! | `Error::Io` whose message is "no such file" | `FileNotFoundError` |
//! | any other `Error::Io` | `OSError` |
//! | `Error::Syntax`, `Error::Field` | `glint.SceneError` (a `ValueError`) |
//! | `Error::ResourceLimit` | `MemoryError` |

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
    match err {
        glint::Error::Io { message: ref m, .. } if m == "no such file" => PyFileNotFoundError::new_err(message),
        glint::Error::Io { .. } => PyOSError::new_err(message),
        glint::Error::Syntax { .. } | glint::Error::Field { .. } => SceneError::new_err(message),
        glint::Error::ResourceLimit { .. } => PyMemoryError::new_err(message),
    }
}
