//! The one error type of the crate.
//!
//! Design rule: every error renders as a single line that names where the
//! problem is (file, line, field) so that a user can fix their input without
//! reading source code. Nothing in glint panics on bad input.

use std::path::PathBuf;

/// Everything that can go wrong between reading a scene and writing a picture.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file involved.
        path: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// A line of a text file (scene, OBJ, MTL) could not be understood.
    #[error("{}:{line}: {message}", path.display())]
    Syntax {
        /// The file involved.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong, naming the field where there is one.
        message: String,
    },
    /// A value is out of range or inconsistent; `field` is a path such as
    /// `lights[2].cutoff`. `path` is the file it came from, when there is one.
    #[error("{}{field}: {message}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Field {
        /// The file the value came from, if any.
        path: Option<PathBuf>,
        /// Dotted path of the field, e.g. `objects[0].scale`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A request over a resource limit: a render that would not fit in the
    /// memory budget, or an allocation that failed.
    #[error("{message}")]
    ResourceLimit {
        /// What needs how much, and how to ask for less.
        message: String,
    },
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, err: &std::io::Error) -> Self {
        let message = match err.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            _ => err.to_string(),
        };
        Error::Io { path: path.into(), message }
    }

    /// A value error not tied to a file (for scenes built in code).
    pub fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Field { path: None, field: field.into(), message: message.into() }
    }

    /// A request over a resource limit (see [`crate::budget`]).
    pub fn resource_limit(message: impl Into<String>) -> Self {
        Error::ResourceLimit { message: message.into() }
    }

    /// Attach a file to a field error that has none yet.
    pub fn in_file(self, file: impl Into<PathBuf>) -> Self {
        match self {
            Error::Field { path: None, field, message } => Error::Field { path: Some(file.into()), field, message },
            other => other,
        }
    }
}

/// `Result` with glint's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
