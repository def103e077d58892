//! [`EventWriter`]: one new event file per writer, one whole record per write.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::error::EventsError;
use crate::proto::{Event, SummaryValue, What, FILE_VERSION};
use crate::record::frame;

/// The host part of file names when the host name cannot be read.
const FALLBACK_HOST: &str = "sasra";

/// How many numbered names (`.1`, `.2`, ...) to try when the plain name is taken.
const MAX_SUFFIX: u32 = 1000;

/// Writes scalars to a new TensorBoard event file in a run directory.
///
/// [`EventWriter::create`] makes `<dir>/events.out.tfevents.<unix_seconds>.<host>.<pid>`
/// (TensorFlow's naming, seconds zero-padded to ten digits; `.1`, `.2`, ... appended if that name
/// is taken, so no file is ever overwritten) and writes the `file_version: "brain.Event:2"` event
/// first. A resumed run opens a new writer and so adds a file; TensorBoard reads every
/// `*tfevents*` file of the directory, in name order.
///
/// Each record is framed in memory and handed to the OS in one write, so a killed process leaves
/// whole records and at most one partial last record, which TensorBoard's reader (and
/// [`read_events`](crate::read_events)) skip. A write that fails part-way is rolled back.
///
/// ```
/// # fn main() -> Result<(), sasra_events::EventsError> {
/// let dir = std::env::temp_dir().join(format!("sasra-events-doc-{}", std::process::id()));
/// let mut writer = sasra_events::EventWriter::create(&dir)?;
/// writer.add_scalar("train/loss", 1, 0.75, 1_700_000_000.0)?;
/// writer.add_scalar_now("train/lr", 1, 2.5e-4)?;
/// writer.flush()?;
/// let events = sasra_events::read_events(writer.path())?;
/// assert_eq!(events.len(), 3); // file_version, then the two scalars
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct EventWriter {
    path: PathBuf,
    file: File,
    /// Bytes of whole records written: where a failed write is rolled back to.
    len: u64,
}

impl EventWriter {
    /// Creates a new event file in `dir` (made if missing), named and stamped with the system
    /// clock, and writes its `file_version` event.
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, EventsError> {
        Self::create_at(dir, now())
    }

    /// As [`EventWriter::create`], with `wall_time` (seconds since the Unix epoch) for the file
    /// name and the `file_version` event instead of the clock.
    pub fn create_at(dir: impl AsRef<Path>, wall_time: f64) -> Result<Self, EventsError> {
        let dir = dir.as_ref();
        fs::create_dir_all(dir).map_err(|source| EventsError::CreateDir {
            path: dir.to_path_buf(),
            source,
        })?;
        let (path, file) = create_new_file(dir, wall_time)?;
        let mut writer = Self { path, file, len: 0 };
        writer.write_event(&Event {
            wall_time,
            step: 0,
            what: What::FileVersion(FILE_VERSION.to_string()),
        })?;
        Ok(writer)
    }

    /// The event file this writer writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one scalar as `Event { wall_time, step, summary { value { tag, simple_value } } }`.
    ///
    /// `wall_time` is seconds since the Unix epoch, passed in so the caller decides it (the time
    /// the value was measured, or a fixed value in a test). NaN and infinities are written as
    /// they are; TensorBoard shows them.
    pub fn add_scalar(
        &mut self,
        tag: &str,
        step: i64,
        value: f32,
        wall_time: f64,
    ) -> Result<(), EventsError> {
        self.write_event(&Event {
            wall_time,
            step,
            what: What::Summary(vec![SummaryValue {
                tag: tag.to_string(),
                simple_value: Some(value),
            }]),
        })
    }

    /// [`EventWriter::add_scalar`] stamped with the system clock.
    pub fn add_scalar_now(&mut self, tag: &str, step: i64, value: f32) -> Result<(), EventsError> {
        self.add_scalar(tag, step, value, now())
    }

    /// Flushes to the OS and asks it to put the file's data on disk (`fsync`), so records
    /// written so far survive a crash of the machine, not only of the process (each record
    /// already reaches the OS when it is written).
    pub fn flush(&mut self) -> Result<(), EventsError> {
        self.file
            .flush()
            .and_then(|()| self.file.sync_data())
            .map_err(|source| self.write_error(source))
    }

    fn write_event(&mut self, event: &Event) -> Result<(), EventsError> {
        let record = frame(&event.encode());
        match self
            .file
            .write_all(&record)
            .and_then(|()| self.file.flush())
        {
            Ok(()) => {
                self.len += record.len() as u64;
                Ok(())
            }
            Err(source) => {
                // Cut off whatever part of the record reached the file, so the next record
                // follows the last whole one. Best effort: the write's error is the one to report.
                let _ = self.file.set_len(self.len);
                let _ = self.file.seek(SeekFrom::Start(self.len));
                Err(self.write_error(source))
            }
        }
    }

    fn write_error(&self, source: io::Error) -> EventsError {
        EventsError::Write {
            path: self.path.clone(),
            source,
        }
    }
}

/// Seconds since the Unix epoch by the system clock (0 for a clock set before 1970).
fn now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |elapsed| elapsed.as_secs_f64())
}

/// `events.out.tfevents.<seconds, ten digits>.<host>.<pid>`, the name TensorFlow's
/// `EventsWriter` gives its files.
fn file_name(wall_time: f64, host: &str, pid: u32) -> String {
    // `as` saturates and maps NaN to 0; a time before 1970 is clamped to 0.
    let seconds = (wall_time.floor() as i64).max(0);
    format!("events.out.tfevents.{seconds:010}.{host}.{pid}")
}

/// The machine's host name, reduced to characters that are safe in a file name, or
/// [`FALLBACK_HOST`].
fn host_name() -> String {
    let raw = fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| fs::read_to_string("/etc/hostname"))
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .unwrap_or_default();
    sanitize_host(&raw)
}

fn sanitize_host(raw: &str) -> String {
    let host: String = raw
        .trim()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        .collect();
    let host = host.trim_matches('.');
    if host.is_empty() {
        FALLBACK_HOST.to_string()
    } else {
        host.to_string()
    }
}

/// Creates the file under the first free name: the plain one, then `.1`, `.2`, ...
fn create_new_file(dir: &Path, wall_time: f64) -> Result<(PathBuf, File), EventsError> {
    let base = file_name(wall_time, &host_name(), std::process::id());
    let mut suffix = 0;
    loop {
        let path = if suffix == 0 {
            dir.join(&base)
        } else {
            dir.join(format!("{base}.{suffix}"))
        };
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(file) => return Ok((path, file)),
            Err(err) if err.kind() == io::ErrorKind::AlreadyExists && suffix < MAX_SUFFIX => {
                suffix += 1;
            }
            Err(source) => return Err(EventsError::Create { path, source }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_tensorflow() {
        assert_eq!(
            file_name(1_700_000_000.9, "box", 42),
            "events.out.tfevents.1700000000.box.42"
        );
        assert_eq!(file_name(5.0, "h", 1), "events.out.tfevents.0000000005.h.1");
        assert_eq!(
            file_name(-3.0, "h", 1),
            "events.out.tfevents.0000000000.h.1"
        );
        assert_eq!(
            file_name(f64::NAN, "h", 1),
            "events.out.tfevents.0000000000.h.1"
        );
    }

    #[test]
    fn host_names_are_file_safe() {
        assert_eq!(sanitize_host("gpu-07.lab\n"), "gpu-07.lab");
        assert_eq!(sanitize_host("a/b c"), "abc");
        assert_eq!(sanitize_host(""), "sasra");
        assert_eq!(sanitize_host(" ..\n"), "sasra");
        assert!(!host_name().is_empty());
    }
}
