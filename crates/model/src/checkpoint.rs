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

/// Bytes per element of a safetensors dtype, where we know it.
fn dtype_bytes(dtype: &str) -> Option<u64> {
    Some(match dtype {
        "F64" | "I64" | "U64" => 8,
        "F32" | "I32" | "U32" => 4,
        "F16" | "BF16" | "I16" | "U16" => 2,
        "I8" | "U8" | "BOOL" | "F8_E4M3" | "F8_E5M2" => 1,
        _ => return None,
    })
}

/// Reads a safetensors file's header and checks that every tensor's data is there, before
/// burn-store maps the file: a truncated file names the first tensor it cuts, a file that is
/// not safetensors says so (burn-store says only "incomplete metadata" or "header too large").
pub(crate) fn check_safetensors(path: &Path) -> Result<(), ModelError> {
    let fail = |message: String| ModelError::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let (header, data_len) = read_safetensors_header(path)?;
    let tensors = header
        .as_object()
        .ok_or_else(|| fail("not a safetensors file: its header is not a JSON object".into()))?;
    let mut spans = tensors
        .iter()
        .filter(|(name, _)| *name != "__metadata__")
        .map(|(name, entry)| {
            tensor_span(entry)
                .map(|(start, end)| (end, start, name))
                .map_err(|problem| fail(format!("tensor `{name}`: {problem}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    spans.sort();
    let cut: Vec<_> = spans.iter().filter(|(end, ..)| *end > data_len).collect();
    if let Some(&&(end, start, name)) = cut.first() {
        return Err(fail(format!(
            "truncated: tensor `{name}` needs bytes {start}..{end} of the data, but the file \
             holds {data_len} after its header ({} bytes short; {} of {} tensors cut)",
            end - data_len,
            cut.len(),
            spans.len()
        )));
    }
    if let Some(&(end, _, name)) = spans.last().filter(|(end, ..)| *end < data_len) {
        return Err(fail(format!(
            "damaged: {} bytes follow the data of the last tensor, `{name}`, which ends at \
             byte {end} of {data_len}",
            data_len - end
        )));
    }
    Ok(())
}

/// A safetensors file's JSON header and the length of the data after it.
fn read_safetensors_header(path: &Path) -> Result<(serde_json::Value, u64), ModelError> {
    use std::io::Read;
    let fail = |message: String| ModelError::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let mut file = std::fs::File::open(path).map_err(io(path))?;
    let file_len = file.metadata().map_err(io(path))?.len();
    if file_len < 8 {
        return Err(fail(format!(
            "not a safetensors file: {file_len} bytes, less than its 8-byte header length"
        )));
    }
    let mut len = [0u8; 8];
    file.read_exact(&mut len).map_err(io(path))?;
    let header_len = u64::from_le_bytes(len);
    if header_len > file_len - 8 {
        return Err(fail(format!(
            "not a safetensors file, or truncated: its first 8 bytes give a header of \
             {header_len} bytes, but only {} bytes follow them",
            file_len - 8
        )));
    }
    let mut header = vec![0u8; header_len as usize];
    file.read_exact(&mut header).map_err(io(path))?;
    let header = serde_json::from_slice(&header).map_err(|e| {
        fail(format!(
            "not a safetensors file: its header is not JSON ({e})"
        ))
    })?;
    Ok((header, file_len - 8 - header_len))
}

/// A tensor's `data_offsets` from its header entry, checked against its dtype and shape.
fn tensor_span(entry: &serde_json::Value) -> Result<(u64, u64), String> {
    let bad = || "its header entry needs a dtype, a shape and two data_offsets".to_string();
    let numbers = |key: &str| -> Option<Vec<u64>> {
        entry[key]
            .as_array()?
            .iter()
            .map(serde_json::Value::as_u64)
            .collect()
    };
    let dtype = entry["dtype"].as_str().ok_or_else(bad)?;
    let shape = numbers("shape").ok_or_else(bad)?;
    let &[start, end] = numbers("data_offsets").ok_or_else(bad)?.as_slice() else {
        return Err(bad());
    };
    let needed =
        dtype_bytes(dtype).and_then(|b| shape.iter().try_fold(b, |acc, &d| acc.checked_mul(d)));
    match needed {
        Some(needed) if end.checked_sub(start) != Some(needed) => Err(format!(
            "data_offsets {start}..{end} do not hold its {dtype} shape {shape:?} ({needed} bytes)"
        )),
        _ => Ok((start, end)),
    }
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
    check_safetensors(path)?;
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
