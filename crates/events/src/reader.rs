//! Reading event files back: our own decoder, for our tools and tests. It reads what
//! [`EventWriter`](crate::EventWriter) writes and scalars written by TensorFlow or TensorBoard's
//! writers; other summary kinds are named, not decoded.

use std::fs;
use std::path::{Path, PathBuf};

use crate::error::EventsError;
use crate::proto::Event;
use crate::record::{next_record, Next};

/// The events of one file, and how many bytes of a partial last record followed them.
#[derive(Debug, Clone, PartialEq)]
pub struct EventFile {
    /// Every whole record's event, in file order (the `file_version` event first).
    pub events: Vec<Event>,
    /// Bytes after the last whole record that do not make a whole record: 0 for a file closed
    /// cleanly, more when the writing process was killed mid-record (or is still writing).
    pub truncated_tail_bytes: u64,
}

/// Reads every event of the file at `path`, skipping a partial last record as TensorBoard
/// does (see [`read_event_file`] to learn whether there was one).
pub fn read_events(path: impl AsRef<Path>) -> Result<Vec<Event>, EventsError> {
    read_event_file(path).map(|file| file.events)
}

/// Reads every event of the file at `path` and measures a partial last record.
///
/// A whole record whose checksums do not match, or whose data is not an `Event`, is an
/// [`EventsError::Corrupt`] naming its offset: unlike a cut-off tail, that is not what a killed
/// writer leaves.
pub fn read_event_file(path: impl AsRef<Path>) -> Result<EventFile, EventsError> {
    let path = path.as_ref();
    let bytes = fs::read(path).map_err(|source| EventsError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let corrupt = |offset: usize, problem: String| EventsError::Corrupt {
        path: path.to_path_buf(),
        offset: offset as u64,
        problem,
    };
    let mut events = Vec::new();
    let mut at = 0;
    loop {
        match next_record(&bytes, at) {
            Next::Record { data, next } => {
                events.push(Event::decode(data).map_err(|problem| corrupt(at, problem))?);
                at = next;
            }
            Next::End => {
                return Ok(EventFile {
                    events,
                    truncated_tail_bytes: 0,
                })
            }
            Next::Truncated => {
                return Ok(EventFile {
                    events,
                    truncated_tail_bytes: (bytes.len() - at) as u64,
                })
            }
            Next::Corrupt(problem) => return Err(corrupt(at, problem.to_string())),
        }
    }
}

/// The event files of a run directory as TensorBoard finds them: the files whose name contains
/// `tfevents`, sorted by name (the order TensorBoard reads them in).
pub fn list_event_files(dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, EventsError> {
    let dir = dir.as_ref();
    let read_error = |source| EventsError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).map_err(read_error)? {
        let entry = entry.map_err(read_error)?;
        let is_events = entry.file_name().to_string_lossy().contains("tfevents");
        if is_events && entry.file_type().map_err(read_error)?.is_file() {
            files.push(entry.path());
        }
    }
    files.sort();
    Ok(files)
}
