//! Reading and writing the gzip JSON files. Readers parse to a JSON tree first and then each
//! episode on its own, so an error can name the episode as well as the field.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;
use flate2::Compression;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

use crate::episode::{Dataset, Episode};
use crate::error::{DataError, Location};
use crate::ground_truth::{GroundTruth, GroundTruthMap};
use crate::pyjson::PythonFormatter;
use crate::validate::{validate, validate_ground_truth};
use crate::vocab::Vocab;

/// Fixed so the same dataset always gives the same bytes (zlib's default level).
const GZIP_LEVEL: u32 = 6;

/// Reads and validates a `{split}.json.gz`.
///
/// # Errors
/// A [`DataError`] naming the file, and the episode and field where there is one.
pub fn read_dataset(path: &Path) -> Result<Dataset, DataError> {
    dataset_from_json(path, &read_json(path)?)
}

/// A dataset from the JSON text of a `{split}.json` (not compressed), checked as
/// [`read_dataset`] checks a file; `path` is the name errors give (where it will be written).
///
/// # Errors
/// A [`DataError`] naming `path`, and the episode and field where there is one.
pub fn parse_dataset(path: &Path, json: &str) -> Result<Dataset, DataError> {
    let root: Value = serde_json::from_str(json).map_err(|e| {
        shape(
            path,
            Location::TopLevel,
            &format!("not JSON ({e}); expected a VLN-CE dataset object"),
        )
    })?;
    dataset_from_json(path, &root)
}

fn dataset_from_json(path: &Path, root: &Value) -> Result<Dataset, DataError> {
    let top = top_object(path, root, &["episodes", "instruction_vocab"])?;
    let instruction_vocab: Vocab = parse_at(path, Location::Vocab, &top["instruction_vocab"])?;
    let Value::Array(items) = &top["episodes"] else {
        return Err(shape(
            path,
            Location::TopLevel,
            "`episodes` is not an array; expected a list of episodes",
        ));
    };
    let episodes = items
        .iter()
        .enumerate()
        .map(|(i, v)| parse_episode(path, i, v))
        .collect::<Result<_, _>>()?;
    let dataset = Dataset {
        episodes,
        instruction_vocab,
    };
    validate(&dataset).map_err(|e| e.in_file(path))?;
    Ok(dataset)
}

fn parse_episode(path: &Path, index: usize, value: &Value) -> Result<Episode, DataError> {
    let id = value.get("episode_id").and_then(Value::as_u64);
    parse_at(path, Location::Episode { index, id }, value)
}

/// Reads and validates a `{split}_gt.json.gz`.
///
/// # Errors
/// A [`DataError`] naming the file, and the episode key and field where there is one; a key
/// that is not a decimal integer is one.
pub fn read_ground_truth(path: &Path) -> Result<GroundTruthMap, DataError> {
    let root = read_json(path)?;
    let top = top_object(path, &root, &[])?;
    let mut entries = GroundTruthMap::new();
    for (key, value) in top {
        let at = Location::GroundTruth { key: key.clone() };
        let id = parse_key(key).ok_or_else(|| {
            shape(
                path,
                at.clone(),
                "key is not an episode id; expected a decimal integer such as \"632\"",
            )
        })?;
        entries.insert(id, parse_at::<GroundTruth>(path, at, value)?);
    }
    validate_ground_truth(&entries).map_err(|e| e.in_file(path))?;
    Ok(entries)
}

/// A key in canonical decimal form only, so that writing it back gives the same key.
fn parse_key(key: &str) -> Option<u64> {
    key.parse::<u64>().ok().filter(|id| id.to_string() == key)
}

/// Validates `dataset` and writes it to `path` atomically.
///
/// # Errors
/// [`DataError::Invalid`] (nothing is written) or [`DataError::Io`].
pub fn write_dataset(dataset: &Dataset, path: &Path) -> Result<(), DataError> {
    validate(dataset).map_err(|e| e.in_file(path))?;
    write_json(path, dataset)
}

/// Validates `ground_truth` and writes it to `path` atomically, keys in ascending order.
///
/// # Errors
/// [`DataError::Invalid`] (nothing is written) or [`DataError::Io`].
pub fn write_ground_truth(ground_truth: &GroundTruthMap, path: &Path) -> Result<(), DataError> {
    validate_ground_truth(ground_truth).map_err(|e| e.in_file(path))?;
    write_json(path, ground_truth)
}

fn read_json(path: &Path) -> Result<Value, DataError> {
    let bytes = fs::read(path).map_err(|source| DataError::Io {
        path: path.to_owned(),
        source,
    })?;
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        return Err(DataError::NotGzip {
            path: path.to_owned(),
        });
    }
    let mut json = Vec::new();
    MultiGzDecoder::new(bytes.as_slice())
        .read_to_end(&mut json)
        .map_err(|source| DataError::Gzip {
            path: path.to_owned(),
            source,
        })?;
    serde_json::from_slice(&json).map_err(|source| DataError::Json {
        path: path.to_owned(),
        source,
    })
}

/// The top-level object; with `keys`, exactly those keys.
fn top_object<'a>(
    path: &Path,
    root: &'a Value,
    keys: &[&str],
) -> Result<&'a Map<String, Value>, DataError> {
    let expected = if keys.is_empty() {
        "an object keyed by episode id".to_owned()
    } else {
        format!("an object with keys {keys:?}")
    };
    let Value::Object(top) = root else {
        return Err(shape(
            path,
            Location::TopLevel,
            &format!("found {}, expected {expected}", kind(root)),
        ));
    };
    let unknown = top.keys().find(|k| !keys.contains(&k.as_str()));
    let missing = keys.iter().find(|k| !top.contains_key(**k));
    match (keys.is_empty(), unknown, missing) {
        (false, Some(k), _) => Err(shape(
            path,
            Location::TopLevel,
            &format!("unknown key {k:?}, expected {expected}"),
        )),
        (false, _, Some(k)) => Err(shape(
            path,
            Location::TopLevel,
            &format!("missing key {k:?}, expected {expected}"),
        )),
        _ => Ok(top),
    }
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn shape(path: &Path, location: Location, problem: &str) -> DataError {
    DataError::Shape {
        path: path.to_owned(),
        location,
        problem: problem.to_owned(),
    }
}

/// Deserialises `value`, naming the field inside it (`goals[0].radius`) on error.
fn parse_at<T: DeserializeOwned>(
    path: &Path,
    location: Location,
    value: &Value,
) -> Result<T, DataError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." { String::new() } else { field };
        DataError::Field {
            path: path.to_owned(),
            location,
            field,
            message: e.inner().to_string(),
        }
    })
}

/// Writes `path.tmp`, then renames it over `path`, so a reader never sees half a file.
fn write_json(path: &Path, value: &impl Serialize) -> Result<(), DataError> {
    let tmp = tmp_path(path);
    let result = write_gzip_json(&tmp, value).and_then(|()| fs::rename(&tmp, path));
    result.map_err(|source| {
        let _ = fs::remove_file(&tmp);
        DataError::Io {
            path: path.to_owned(),
            source,
        }
    })
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".tmp");
    PathBuf::from(name)
}

/// gzip with no name and mtime 0 in its header (flate2's `GzEncoder` default), so the bytes
/// depend only on the content.
fn write_gzip_json(path: &Path, value: &impl Serialize) -> std::io::Result<()> {
    let file = fs::File::create(path)?;
    let mut gz = GzEncoder::new(std::io::BufWriter::new(file), Compression::new(GZIP_LEVEL));
    let mut ser = serde_json::Serializer::with_formatter(&mut gz, PythonFormatter);
    value.serialize(&mut ser).map_err(std::io::Error::other)?;
    let mut file = gz
        .finish()?
        .into_inner()
        .map_err(std::io::IntoInnerError::into_error)?;
    file.flush()?;
    file.sync_all()
}

/// `{split}_gt.json.gz` beside `{split}.json.gz`.
///
/// ```
/// use std::path::Path;
/// let gt = sasra_data::ground_truth_path(Path::new("data/val_seen.json.gz"));
/// assert_eq!(gt, Path::new("data/val_seen_gt.json.gz"));
/// ```
pub fn ground_truth_path(split_file: &Path) -> PathBuf {
    let name = split_file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let gt = match name.strip_suffix(".json.gz") {
        Some(stem) => format!("{stem}_gt.json.gz"),
        None => format!("{name}_gt.json.gz"),
    };
    split_file.with_file_name(gt)
}
