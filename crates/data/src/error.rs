//! The crate's one error type: every variant names the file, and where it can, the episode and
//! the field, so a user can find and fix the line that is wrong.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file a problem sits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole (its top-level object).
    TopLevel,
    /// `instruction_vocab`.
    Vocab,
    /// `episodes[index]`; `id` is its `episode_id` when that could be read.
    Episode {
        /// Position in the `episodes` array.
        index: usize,
        /// The episode's `episode_id`, if it parsed.
        id: Option<u64>,
    },
    /// One entry of a `{split}_gt.json.gz` object, by its key as written in the file.
    GroundTruth {
        /// The episode id key, verbatim.
        key: String,
    },
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TopLevel => write!(f, "top level"),
            Self::Vocab => write!(f, "instruction_vocab"),
            Self::Episode {
                index,
                id: Some(id),
            } => write!(f, "episode {id} (index {index})"),
            Self::Episode { index, id: None } => write!(f, "episode at index {index}"),
            Self::GroundTruth { key } => write!(f, "ground truth for episode \"{key}\""),
        }
    }
}

/// Everything that can go wrong reading, validating or writing episode files.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The file could not be opened, read, written or renamed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The bytes do not start with the gzip magic number.
    #[error("{}: not a gzip file (expected a gzip-compressed JSON file such as val_unseen.json.gz)", path.display())]
    NotGzip {
        /// The file.
        path: PathBuf,
    },
    /// The gzip stream is cut short or corrupt.
    #[error("{}: gzip stream is truncated or corrupt ({source}); re-download or re-generate the file", path.display())]
    Gzip {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        source: std::io::Error,
    },
    /// The decompressed bytes are not JSON.
    #[error("{}: not valid JSON: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error, with line and column.
        source: serde_json::Error,
    },
    /// The JSON parses but is not the object VLN-CE writes.
    #[error("{}: {location}: {problem}", path.display())]
    Shape {
        /// The file.
        path: PathBuf,
        /// Where.
        location: Location,
        /// What was found and what was expected.
        problem: String,
    },
    /// A field is missing or has the wrong type (serde's message, with the path inside the
    /// episode, e.g. `goals[0].radius`).
    #[error("{}: {location}{}: {message}", path.display(), in_field(field))]
    Field {
        /// The file.
        path: PathBuf,
        /// Where.
        location: Location,
        /// The path of the field inside the location; empty when serde's message names it
        /// (`missing field `scene_id``).
        field: String,
        /// What serde said (it says what it expected).
        message: String,
    },
    /// Every field parses but a value breaks an invariant of the format.
    #[error("{}: {location}: field `{field}`: {problem}", show(path))]
    Invalid {
        /// The file, or `None` for a dataset validated in memory.
        path: Option<PathBuf>,
        /// Where.
        location: Location,
        /// The path of the field inside the location.
        field: String,
        /// The value found and what was expected.
        problem: String,
    },
    /// A `scene_id` that would leave the scenes directory, or a scene file that is not there.
    #[error("scene `{scene_id}`: {problem}")]
    Scene {
        /// The scene id as written in the episode.
        scene_id: String,
        /// Why it was refused.
        problem: String,
    },
    /// A `--split` that is neither a split file nor a split directory holding one.
    #[error("{}: {problem}", path.display())]
    Split {
        /// The path as given.
        path: PathBuf,
        /// What was expected.
        problem: String,
    },
}

fn in_field(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!(": field `{field}`")
    }
}

fn show(path: &Option<PathBuf>) -> String {
    path.as_deref()
        .map_or_else(|| "(in memory)".to_owned(), |p| p.display().to_string())
}

impl DataError {
    /// An [`DataError::Invalid`] without a file yet; readers attach theirs with [`Self::in_file`].
    pub(crate) fn invalid(location: Location, field: impl Into<String>, problem: String) -> Self {
        let field = field.into();
        Self::Invalid {
            path: None,
            location,
            field,
            problem,
        }
    }

    /// Attaches `file` to a validation error that was found in memory.
    pub(crate) fn in_file(self, file: &Path) -> Self {
        match self {
            Self::Invalid {
                path: None,
                location,
                field,
                problem,
            } => Self::Invalid {
                path: Some(file.to_owned()),
                location,
                field,
                problem,
            },
            other => other,
        }
    }
}
