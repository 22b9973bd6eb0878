//! One error type for the whole crate.
//!
//! Every error names *where* the problem is (the file, when there is one, and
//! the field path inside it, such as `drones[2].camera.focal_px`) and *what*
//! was found there, so that a user of a C/C++ host or a DCC plug-in can fix
//! their input without reading vp4d's source.

use std::fmt;
use std::path::{Path, PathBuf};

/// Coarse classification of an [`Error`]; the C ABI maps it to a status code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A file could not be read or written.
    Io,
    /// The text of a file is not well-formed (YAML/JSON/TOML/CSV/NPY syntax,
    /// wrong types, unknown keys).
    Parse,
    /// The input is well-formed but a value is out of its domain (NaN,
    /// negative size, wrong length, a drone inside an obstacle, ...).
    Invalid,
    /// A valid request that this build or this file format cannot serve.
    Unsupported,
    /// No valid plan exists (a drone boxed in by obstacles, actors or drones).
    Infeasible,
    /// Valid, but the work would need more memory than the budget allows
    /// ([`crate::budget`]); refused before anything was allocated.
    TooLarge,
}

/// The error returned by every fallible vp4d call.
#[derive(Debug, thiserror::Error)]
pub struct Error {
    kind: ErrorKind,
    file: Option<PathBuf>,
    field: String,
    value: Option<String>,
    message: String,
    #[source]
    source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    fn new(kind: ErrorKind, field: impl Into<String>, message: impl Into<String>) -> Self {
        Error { kind, file: None, field: field.into(), value: None, message: message.into(), source: None }
    }

    /// A value outside its domain: `field` is the path, `value` what was found.
    pub fn invalid(field: impl Into<String>, value: impl fmt::Display, reason: impl Into<String>) -> Self {
        let mut e = Self::new(ErrorKind::Invalid, field, reason);
        e.value = Some(value.to_string());
        e
    }

    /// Malformed text at `field` (empty for the whole document).
    pub fn parse(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Parse, field, message)
    }

    /// No valid plan exists; `field` names what is stuck.
    pub fn infeasible(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Infeasible, field, message)
    }

    /// Work over the memory budget: `field = value` drives the estimate,
    /// which the message states beside the budget.
    pub fn too_large(field: impl Into<String>, value: impl fmt::Display, message: impl Into<String>) -> Self {
        let mut e = Self::new(ErrorKind::TooLarge, field, message);
        e.value = Some(value.to_string());
        e
    }

    /// A request this build or format cannot serve.
    pub fn unsupported(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Unsupported, field, message)
    }

    /// A failed read or write of `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        let mut e = Self::new(ErrorKind::Io, "", source.to_string());
        e.file = Some(path.to_path_buf());
        e.source = Some(Box::new(source));
        e
    }

    /// Attaches the file the error came from, unless one is already known
    /// (an error inside a `.npy` referenced by a YAML names the `.npy`).
    pub fn in_file(mut self, path: &Path) -> Self {
        if self.file.is_none() {
            self.file = Some(path.to_path_buf());
        }
        self
    }

    /// Prefixes the field path, e.g. `heights` inside `height_map`.
    pub fn at(mut self, prefix: &str) -> Self {
        self.field = join_path(prefix, &self.field);
        self
    }

    /// Replaces the field path (used to translate native paths into the
    /// names of an imported format).
    pub fn with_field(mut self, field: String) -> Self {
        self.field = field;
        self
    }

    /// Records the offending value (`field = value: reason`).
    pub fn with_value(mut self, value: impl fmt::Display) -> Self {
        self.value = Some(value.to_string());
        self
    }

    /// Replaces the reason.
    pub(crate) fn with_message(mut self, message: String) -> Self {
        self.message = message;
        self
    }

    /// The coarse kind.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The file the error is in, when there is one.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The field path, like `drones[2].camera.focal_px`; empty for the whole input.
    pub fn field(&self) -> &str {
        &self.field
    }

    /// The offending value as text, when there is one.
    pub fn value(&self) -> Option<&str> {
        self.value.as_deref()
    }

    /// The reason, without file, field and value.
    pub fn message(&self) -> &str {
        &self.message
    }
}

/// Joins two field paths: `a` + `b` = `a.b`, `a` + `[3]` = `a[3]`.
pub(crate) fn join_path(prefix: &str, rest: &str) -> String {
    match (prefix.is_empty(), rest.is_empty()) {
        (true, _) => rest.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) if rest.starts_with('[') => format!("{prefix}{rest}"),
        (false, false) => format!("{prefix}.{rest}"),
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        if !self.field.is_empty() {
            f.write_str(&self.field)?;
            if let Some(v) = &self.value {
                write!(f, " = {v}")?;
            }
            f.write_str(": ")?;
        } else if let Some(v) = &self.value {
            write!(f, "{v}: ")?;
        }
        f.write_str(&self.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_file_field_and_value() {
        let e =
            Error::invalid("camera.focal_px", -5.0, "must be positive").at("drones[2]").in_file(Path::new("a.yaml"));
        assert_eq!(e.to_string(), "a.yaml: drones[2].camera.focal_px = -5: must be positive");
        assert_eq!(e.kind(), ErrorKind::Invalid);
        assert_eq!(join_path("a", "[1].b"), "a[1].b");
        assert_eq!(join_path("", "x"), "x");
    }
}
