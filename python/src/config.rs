//! What the Python caller configures: the split and scenes, the task contract as a dict of
//! `EnvConfig`'s fields (checked by the same serde types as `sasra`'s JSON, so an unknown or
//! mistyped field is refused by name), and the sensors by name.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sasra_env::{EnvConfig, SensorSet};
use sasra_eval::OpenSplit;
use sasra_metrics::MetricsConfig;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::sasra_err;

/// The sensor names `sensors=` takes.
pub const SENSOR_NAMES: [&str; 3] = ["rgb", "depth", "semantic"];

/// `config` (a dict of `EnvConfig` fields, VLN-CE's values where absent) with `sensors` (names
/// from [`SENSOR_NAMES`]) replacing its sensor set when given.
pub fn env_config(
    config: Option<&Bound<'_, PyDict>>,
    sensors: Option<Vec<String>>,
) -> PyResult<EnvConfig> {
    let mut cfg = match config {
        None => EnvConfig::default(),
        Some(dict) => {
            let json: String = dict
                .py()
                .import("json")?
                .call_method1("dumps", (dict,))?
                .extract()?;
            serde_json::from_str(&json).map_err(|e| sasra_err(format!("config: {e}")))?
        }
    };
    if let Some(names) = sensors {
        cfg.sensors = sensor_set(&names)?;
    }
    if cfg.max_steps == 0 {
        return Err(sasra_err("config: max_steps is 0; expected at least 1"));
    }
    Ok(cfg)
}

/// The sensor set of `names`.
pub fn sensor_set(names: &[String]) -> PyResult<SensorSet> {
    let mut set = SensorSet::NONE;
    for name in names {
        match name.as_str() {
            "rgb" => set.rgb = true,
            "depth" => set.depth = true,
            "semantic" => set.semantic = true,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "sensors: unknown sensor {other:?}; expected some of {SENSOR_NAMES:?}"
                )))
            }
        }
    }
    Ok(set)
}

/// Opens `split` (a split file or directory) against `scenes`, with the ground truth `gt` or
/// the one beside the split, reading with the GIL released.
pub fn open_split(
    py: Python<'_>,
    split: PathBuf,
    scenes: PathBuf,
    gt: Option<PathBuf>,
    env: EnvConfig,
) -> PyResult<Arc<OpenSplit>> {
    py.detach(move || {
        let file = sasra_data::resolve_split(&split).map_err(|e| e.to_string())?;
        OpenSplit::open(
            &file,
            gt.as_deref(),
            Path::new(&scenes),
            env,
            MetricsConfig::default(),
        )
        .map(Arc::new)
        .map_err(|e| e.to_string())
    })
    .map_err(sasra_err)
}
