//! The crate's one error type: every variant names the file or directory it is about.

use std::path::PathBuf;

/// Everything that can go wrong writing or reading event files.
#[derive(Debug, thiserror::Error)]
pub enum EventsError {
    /// The run directory could not be created.
    #[error("{}: cannot create the event file's directory: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The event file could not be created (no free name, no permission, ...).
    #[error("{}: cannot create the event file: {source}", path.display())]
    Create {
        /// The file (or, when no free name was found, the last name tried).
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A record could not be written, or the file could not be flushed to disk.
    #[error("{}: cannot write to the event file: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file or directory could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file or directory.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A complete record fails its checksum or does not decode as an `Event`.
    #[error("{}: record at byte {offset}: {problem}; the file is corrupt from there on", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Where the record's length header starts.
        offset: u64,
        /// What is wrong with it.
        problem: String,
    },
}
