//! Checkpoints: `<dir>/checkpoint.safetensors` (burn-store) and `<dir>/config.json` (the
//! resolved [`ModelConfig`]), both written atomically (a temp file in the same directory, then
//! a rename). Loading checks every tensor's presence and shape and names the file and the tensor
//! (or the config field) that does not fit.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::store::{ApplyError, ModuleSnapshot, SafetensorsStore};

use crate::{Model, ModelConfig, ModelError};

/// File name of the weights inside a checkpoint directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.safetensors";
/// File name of the config inside a checkpoint directory.
pub const CONFIG_FILE: &str = "config.json";

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ModelError + '_ {
    move |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn temp_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes a module's weights to `path` atomically, with a canonical header
/// ([`canonical_safetensors`]): serialised in memory, written once to a temporary file
/// beside `path`, renamed.
pub(crate) fn save_module_weights<M: Module>(module: &M, path: &Path) -> Result<(), ModelError> {
    let failed = |message: String| ModelError::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let mut store = SafetensorsStore::from_bytes(None);
    module
        .save_into(&mut store)
        .map_err(|e| failed(e.to_string()))?;
    let bytes = store.get_bytes().map_err(|e| failed(e.to_string()))?;
    let canonical = canonical_safetensors(&bytes).map_err(failed)?;
    let tmp = temp_beside(path);
    std::fs::write(&tmp, canonical).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// A safetensors file with its JSON header's keys in sorted order (at every level), padded
/// with spaces so the data stays 8-byte aligned; the data is unchanged (its offsets are
/// relative to the end of the header). burn-store writes `__metadata__` from a hash map, so
/// the same weights gave different bytes from run to run.
fn canonical_safetensors(bytes: &[u8]) -> Result<Vec<u8>, String> {
    fn sorted(v: &serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(map) => {
                let mut keys: Vec<&String> = map.keys().collect();
                keys.sort();
                serde_json::Value::Object(
                    keys.into_iter()
                        .map(|k| (k.clone(), sorted(&map[k])))
                        .collect(),
                )
            }
            other => other.clone(),
        }
    }
    let len = bytes
        .get(..8)
        .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as usize)
        .ok_or("shorter than a safetensors header")?;
    let header = bytes
        .get(8..8usize.saturating_add(len))
        .ok_or("the header runs past the end of the file")?;
    let header: serde_json::Value =
        serde_json::from_slice(header).map_err(|e| format!("header: {e}"))?;
    let mut text = serde_json::to_string(&sorted(&header)).map_err(|e| e.to_string())?;
    while text.len() % 8 != 0 {
        text.push(' ');
    }
    let mut out = Vec::with_capacity(bytes.len() + 8);
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(&bytes[8 + len..]);
    Ok(out)
}

/// Turns burn-store's apply diagnostics into one error naming the file and the tensor.
pub(crate) fn check_apply<S: AsRef<str>>(
    path: &Path,
    errors: &[ApplyError],
    missing: &[(String, String)],
    unused: &[S],
) -> Result<(), ModelError> {
    let fail = |message: String| {
        Err(ModelError::Checkpoint {
            path: path.to_path_buf(),
            message,
        })
    };
    if let Some(e) = errors.first() {
        return fail(match e {
            ApplyError::ShapeMismatch {
                path,
                expected,
                found,
            } => {
                format!(
                    "tensor `{path}` has shape {:?}, the model needs {:?}",
                    found.as_slice(),
                    expected.as_slice()
                )
            }
            other => other.to_string(),
        });
    }
    if let Some((name, _)) = missing.first() {
        return fail(format!(
            "tensor `{name}` is missing ({} missing in all)",
            missing.len()
        ));
    }
    if let Some(name) = unused.first() {
        return fail(format!(
            "tensor `{}` is not part of this model",
            name.as_ref()
        ));
    }
    Ok(())
}

/// Loads weights into a module, checking that the file fits it exactly.
pub(crate) fn load_module_weights<M: Module>(
    module: &mut M,
    path: &Path,
) -> Result<(), ModelError> {
    if !path.is_file() {
        return Err(ModelError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let mut store = SafetensorsStore::from_file(path)
        .validate(false)
        .allow_partial(true);
    let result = module
        .load_from(&mut store)
        .map_err(|e| ModelError::Checkpoint {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    check_apply(path, &result.errors, &result.missing, &result.unused)
}

/// Saves `model` and `cfg` to `dir` (created if needed); returns the weights' path.
pub fn save_checkpoint(
    dir: &Path,
    model: &Model,
    cfg: &ModelConfig,
) -> Result<PathBuf, ModelError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let weights = dir.join(CHECKPOINT_FILE);
    save_module_weights(model, &weights)?;
    let config = dir.join(CONFIG_FILE);
    let json = serde_json::to_string_pretty(cfg).map_err(|e| ModelError::Json {
        path: config.clone(),
        message: e.to_string(),
    })?;
    let tmp = temp_beside(&config);
    std::fs::write(&tmp, json + "\n").map_err(io(&tmp))?;
    std::fs::rename(&tmp, &config).map_err(io(&config))?;
    Ok(weights)
}

/// Reads a `config.json`; errors name the file and the field.
pub fn read_config(path: &Path) -> Result<ModelConfig, ModelError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let cfg: ModelConfig = serde_json::from_str(&text).map_err(|e| ModelError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    cfg.validate().map_err(|e| ModelError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(cfg)
}

/// FNV-1a 64 of `bytes`: the content hash behind checkpoint identities, stable parameter ids
/// and the feature store's record checksums.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// [`fnv1a`] of a file's bytes as 16 hex digits: which weights (or data) produced a result.
///
/// # Errors
/// The file cannot be read.
pub fn file_digest(path: &Path) -> Result<String, ModelError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    Ok(format!("{:016x}", fnv1a(&bytes)))
}

/// Loads a checkpoint on the CPU inference device: the weights at `weights`
/// (`…/checkpoint.safetensors`) and the `config.json` beside them.
pub fn load_checkpoint(weights: &Path) -> Result<(Model, ModelConfig), ModelError> {
    load_checkpoint_on(weights, &crate::backend::cpu())
}

/// [`load_checkpoint`] onto a given device.
pub fn load_checkpoint_on(
    weights: &Path,
    device: &burn::tensor::Device,
) -> Result<(Model, ModelConfig), ModelError> {
    let config = weights.parent().unwrap_or(Path::new(".")).join(CONFIG_FILE);
    let cfg = read_config(&config)?;
    let mut model = cfg.init(device, 0)?;
    load_module_weights(&mut model, weights)?;
    Ok((model, cfg))
}
