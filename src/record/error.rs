//! What can go wrong with a recording, each saying what failed, where, and what to do.

use std::path::PathBuf;

/// A recording error. Every variant names the file or URL it is about.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error(
        "cannot create the Rerun recording {}: {reason}; choose a writable path",
        path.display()
    )]
    CreateFile { path: PathBuf, reason: String },
    #[error(
        "writing the Rerun recording {} failed: {reason}; the file holds the data up to the \
         failure (check the free disk space)",
        path.display()
    )]
    Write { path: PathBuf, reason: String },
    #[error(
        "'{url}' is not a Rerun viewer URL ({reason}); use e.g. rerun+http://127.0.0.1:9876/proxy"
    )]
    InvalidUrl { url: String, reason: String },
    #[error("the session description does not fit a {expected}-joint arm: {what}")]
    Mismatch { expected: usize, what: String },
    #[error("cannot start the Rerun recording: {0}")]
    Setup(String),
    #[error("the recorder thread failed: {0}")]
    Thread(String),
    #[error("the backend refused the recorder's subscription: {0}")]
    Backend(String),
}
