//! The one error type of the crate.
//!
//! Design rule: every error renders as a single line that names where the
//! problem is (file, line, field) so that a user can fix their input without
//! reading source code. Nothing in glint panics on bad input.
//!
//! Every error has an [`ErrorKind`] ([`Error::kind`]), so that front ends
//! (the CLI's exit codes, Python's exception classes) choose by kind, never by
//! matching message text.

use std::path::PathBuf;

/// What sort of problem an [`Error`] is; front ends choose their reaction by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A file that was asked for does not exist.
    NotFound,
    /// A line of a text file could not be understood.
    Syntax,
    /// A value is out of range or inconsistent.
    InvalidValue,
    /// Any other failure to open, read or write a file.
    Io,
    /// The request needs more than a resource limit allows (memory, sizes).
    Limit,
}

/// Everything that can go wrong between reading a scene and writing a picture.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that was asked for does not exist (kind [`ErrorKind::NotFound`]).
    #[error("{}: no such file", path.display())]
    NotFound {
        /// The file that does not exist.
        path: PathBuf,
    },
    /// A file could not be opened, read or written (kind [`ErrorKind::Io`]).
    #[error("{}: {message}", path.display())]
    Io {
        /// The file involved.
        path: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// A line of a text file (scene, OBJ, MTL) could not be understood
    /// (kind [`ErrorKind::Syntax`]).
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
    /// `lights[2].cutoff`. `path` is the file it came from, when there is one
    /// (kind [`ErrorKind::InvalidValue`]).
    #[error("{}{field}: {message}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Field {
        /// The file the value came from, if any.
        path: Option<PathBuf>,
        /// Dotted path of the field, e.g. `objects[0].scale`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The request needs more of a resource than a limit allows, e.g. more
    /// memory than the budget; `what` names the field or the quantity
    /// (kind [`ErrorKind::Limit`]). Renders like [`Error::Field`].
    #[error("{}{}{message}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default(),
        if what.is_empty() { String::new() } else { format!("{what}: ") })]
    Limit {
        /// The file the request came from, if any.
        path: Option<PathBuf>,
        /// The field or quantity over the limit, e.g. `image` or `memory`.
        what: String,
        /// What needs how much, the limit, and how to lower the need.
        message: String,
    },
}

impl Error {
    /// An I/O error on `path`; a missing file is [`Error::NotFound`].
    pub fn io(path: impl Into<PathBuf>, err: &std::io::Error) -> Self {
        match err.kind() {
            std::io::ErrorKind::NotFound => Error::NotFound { path: path.into() },
            _ => Error::Io { path: path.into(), message: err.to_string() },
        }
    }

    /// A value error not tied to a file (for scenes built in code).
    pub fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Field { path: None, field: field.into(), message: message.into() }
    }

    /// A request over a resource limit; `what` names the field or quantity
    /// (`image`, `memory`), `message` says what needs how much and how to
    /// lower it.
    pub fn limit(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Limit { path: None, what: what.into(), message: message.into() }
    }

    /// A request over a resource limit whose message names what needs how
    /// much itself (see [`crate::budget`]): no field before it.
    pub fn resource_limit(message: impl Into<String>) -> Self {
        Error::Limit { path: None, what: String::new(), message: message.into() }
    }

    /// What sort of problem this is.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::NotFound { .. } => ErrorKind::NotFound,
            Error::Io { .. } => ErrorKind::Io,
            Error::Syntax { .. } => ErrorKind::Syntax,
            Error::Field { .. } => ErrorKind::InvalidValue,
            Error::Limit { .. } => ErrorKind::Limit,
        }
    }

    /// Attach a file to a field or limit error that has none yet.
    pub fn in_file(self, file: impl Into<PathBuf>) -> Self {
        match self {
            Error::Field { path: None, field, message } => Error::Field { path: Some(file.into()), field, message },
            Error::Limit { path: None, what, message } => Error::Limit { path: Some(file.into()), what, message },
            other => other,
        }
    }

    /// Prefix the field path of a field or limit error: `cutoff` becomes
    /// `lights[2].cutoff` under `prefix = "lights[2]"`. Other errors are
    /// returned as they are.
    pub fn under(self, prefix: &str) -> Self {
        let join = |inner: String| if inner.is_empty() { prefix.to_string() } else { format!("{prefix}.{inner}") };
        match self {
            Error::Field { path, field, message } => Error::Field { path, field: join(field), message },
            Error::Limit { path, what, message } => Error::Limit { path, what: join(what), message },
            other => other,
        }
    }
}

/// `Result` with glint's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_is_not_found_and_says_so() {
        let err = Error::io("a/b.toml", &std::io::Error::from(std::io::ErrorKind::NotFound));
        assert_eq!(err.kind(), ErrorKind::NotFound);
        assert_eq!(err.to_string(), "a/b.toml: no such file");
    }

    #[test]
    fn other_io_errors_are_io() {
        let err = Error::io("x.png", &std::io::Error::from(std::io::ErrorKind::PermissionDenied));
        assert_eq!(err.kind(), ErrorKind::Io);
        assert!(err.to_string().starts_with("x.png: "), "{err}");
    }

    #[test]
    fn a_limit_renders_like_a_field_and_takes_a_file_and_prefix() {
        let err = Error::limit("memory", "needs 5 GiB, the budget is 4 GiB");
        assert_eq!(err.kind(), ErrorKind::Limit);
        assert_eq!(err.to_string(), "memory: needs 5 GiB, the budget is 4 GiB");
        let err = err.under("image").in_file("s.toml");
        assert_eq!(err.to_string(), "s.toml: image.memory: needs 5 GiB, the budget is 4 GiB");
    }

    #[test]
    fn kinds_of_syntax_and_field_errors() {
        let syntax = Error::Syntax { path: "s.toml".into(), line: 3, message: "bad".into() };
        assert_eq!(syntax.kind(), ErrorKind::Syntax);
        let field = Error::field("cutoff", "must be in [0, 90]").under("lights[2]");
        assert_eq!(field.kind(), ErrorKind::InvalidValue);
        assert_eq!(field.to_string(), "lights[2].cutoff: must be in [0, 90]");
    }
}
