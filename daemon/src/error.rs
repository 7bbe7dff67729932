//! The two kinds of failure: [`Fatal`] stops the daemon (or keeps it from starting);
//! a [`JobError`] fails one source, is recorded in the status and logged, and the
//! daemon carries on.

use std::fmt;

/// An error that stops the daemon or keeps it from starting.
#[derive(Debug, thiserror::Error)]
pub enum Fatal {
    /// The config file is missing, malformed or inconsistent.
    #[error("config: {0}")]
    Config(String),
    /// Another process holds an output root.
    #[error("{0}")]
    Locked(String),
    /// The environment failed (watcher, signal handler, output root not writable).
    #[error("{0}")]
    Env(String),
}

/// Why one source could not be brought up to date.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobError {
    /// The source, as shown in status and logs.
    pub path: String,
    /// What went wrong.
    pub reason: String,
}

impl fmt::Display for JobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.reason)
    }
}

impl std::error::Error for JobError {}
