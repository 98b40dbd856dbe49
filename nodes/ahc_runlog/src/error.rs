//! What can go wrong writing or reading a run directory; every error names its file.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RunLogError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}: {reason}", path.display())]
    Format { path: PathBuf, reason: String },
    #[error("MCAP {}: {source}", path.display())]
    Mcap { path: PathBuf, source: mcap::McapError },
    #[error("message definition of `{type_name}`: {reason}")]
    Definition { type_name: String, reason: String },
    #[error("plot {}: {reason}", path.display())]
    Plot { path: PathBuf, reason: String },
}

impl RunLogError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        RunLogError::Io { path: path.to_path_buf(), source }
    }

    pub fn format(path: &Path, reason: impl Into<String>) -> Self {
        RunLogError::Format { path: path.to_path_buf(), reason: reason.into() }
    }

    pub fn mcap(path: &Path, source: mcap::McapError) -> Self {
        RunLogError::Mcap { path: path.to_path_buf(), source }
    }
}
