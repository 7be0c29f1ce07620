//! Errors of the output layer. Every message names the file or the quantity at fault.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An HDF5 call failed; `context` says what was being done to which file or object.
    #[error("HDF5 error while {context}: {source}")]
    Hdf5 {
        context: String,
        #[source]
        source: hdf5::Error,
    },
    /// A low-level HDF5 call returned an error code.
    #[error("HDF5 error while {context}")]
    Hdf5Call { context: String },
    /// A file-system operation failed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The data handed to a writer is inconsistent (wrong shape, duplicate name, ...).
    #[error("invalid output data: {0}")]
    Invalid(String),
    /// Another rank failed; its own error is reported there.
    #[error("output failed on another rank while {0}")]
    OtherRank(String),
    /// Drawing a picture failed.
    #[error("cannot draw {}: {message}", path.display())]
    Plot { path: PathBuf, message: String },
}

impl OutputError {
    pub(crate) fn invalid(msg: impl Into<String>) -> Self {
        Self::Invalid(msg.into())
    }

    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        Self::Io {
            action,
            path: path.into(),
            source,
        }
    }
}

/// Adds the context of an HDF5 call to its error.
pub(crate) trait Hdf5Context<T> {
    fn ctx(self, context: impl FnOnce() -> String) -> Result<T, OutputError>;
}

impl<T> Hdf5Context<T> for hdf5::Result<T> {
    fn ctx(self, context: impl FnOnce() -> String) -> Result<T, OutputError> {
        self.map_err(|source| OutputError::Hdf5 {
            context: context(),
            source,
        })
    }
}
