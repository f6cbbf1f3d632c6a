//! The crate's one error type.
//!
//! Every fallible public function returns [`Result`]. Messages name what failed and
//! where: the file (and line, for text formats), the op and the shapes involved, or the
//! argument and its allowed range. Library code never panics on user input.

use std::fmt;
use std::path::{Path, PathBuf};

/// Result alias used across the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in pileseg.
#[derive(Debug)]
pub enum Error {
    /// An operating-system I/O error on a file or folder.
    Io {
        /// The file or folder involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file exists but its content is not what it should be (corrupt, truncated, wrong
    /// format, wrong sizes, a mesh line that does not parse, weights of another shape).
    Format {
        /// The file involved.
        path: PathBuf,
        /// The 1-based line, for text formats, when known.
        line: Option<usize>,
        /// What is wrong.
        msg: String,
    },
    /// Tensor shapes that do not fit an operation.
    Shape {
        /// The operation, e.g. `"conv2d"`.
        op: &'static str,
        /// The shapes involved and what was expected.
        msg: String,
    },
    /// An argument or input value outside its domain (a click outside the image, NaN
    /// depth, a negative count, a bad option string).
    InvalidInput {
        /// The argument or input, e.g. `"click"`.
        what: String,
        /// Why it is not acceptable.
        msg: String,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().to_path_buf(), source }
    }

    /// An [`Error::Format`] for `path`, with no line.
    pub fn format(path: impl AsRef<Path>, msg: impl Into<String>) -> Self {
        Error::Format { path: path.as_ref().to_path_buf(), line: None, msg: msg.into() }
    }

    /// An [`Error::Format`] for `path` at a 1-based `line`.
    pub fn format_at(path: impl AsRef<Path>, line: usize, msg: impl Into<String>) -> Self {
        Error::Format { path: path.as_ref().to_path_buf(), line: Some(line), msg: msg.into() }
    }

    /// An [`Error::Shape`] for operation `op`.
    pub fn shape(op: &'static str, msg: impl Into<String>) -> Self {
        Error::Shape { op, msg: msg.into() }
    }

    /// An [`Error::InvalidInput`] for argument or input `what`.
    pub fn invalid(what: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::InvalidInput { what: what.into(), msg: msg.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "{}: {}", path.display(), source),
            Error::Format { path, line: Some(line), msg } => {
                write!(f, "{}:{}: {}", path.display(), line, msg)
            }
            Error::Format { path, line: None, msg } => write!(f, "{}: {}", path.display(), msg),
            Error::Shape { op, msg } => write!(f, "{op}: shape mismatch: {msg}"),
            Error::InvalidInput { what, msg } => write!(f, "invalid {what}: {msg}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_file_line_and_op() {
        let e = Error::format_at("meshes/cup.obj", 12, "face index 9 out of range");
        assert_eq!(e.to_string(), "meshes/cup.obj:12: face index 9 out of range");
        let e = Error::shape("conv2d", "input [1, 3, 8, 8] vs weight [4, 2, 3, 3]");
        assert_eq!(e.to_string(), "conv2d: shape mismatch: input [1, 3, 8, 8] vs weight [4, 2, 3, 3]");
        let e = Error::io("x.png", std::io::Error::new(std::io::ErrorKind::NotFound, "gone"));
        assert!(e.to_string().starts_with("x.png: "));
        let e = Error::invalid("click", "(700, 10) is outside the 640x480 image");
        assert_eq!(e.to_string(), "invalid click: (700, 10) is outside the 640x480 image");
    }
}
