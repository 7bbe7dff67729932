//! The crate's error type.
//!
//! Errors say whose fault they are: [`Error::Input`] and [`Error::Parse`] are problems
//! with what the caller handed in, [`Error::Io`] is the environment, and
//! [`Error::Cancelled`] is a progress callback asking to stop. A budget the algorithm
//! cannot reach is not an error: results say so (e.g. `Simplified::reason`).

use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in densify.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file's content is malformed. `line` is 1-based and set for text formats.
    #[error("{path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line for text formats.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The input mesh or the arguments are unusable for the requested operation.
    #[error("invalid input: {0}")]
    Input(String),
    /// The operation was cancelled by a progress callback.
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// An [`Error::Input`] from anything printable.
    pub fn input(msg: impl Into<String>) -> Error {
        Error::Input(msg.into())
    }
}
