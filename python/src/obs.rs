//! Observations as habitat hands them to VLN-CE: one dict of numpy arrays per environment, or
//! (batched) one dict of arrays whose first axis is the environment.
//!
//! | key | dtype, shape | what |
//! |---|---|---|
//! | `rgb` | uint8 (H, W, 3) | the RGB camera, row 0 at the top |
//! | `depth` | float32 (H, W, 1) | depth / max depth, in [0, 1] (habitat's `NORMALIZE_DEPTH`) |
//! | `semantic` | uint32 (H, W) | object instance ids (habitat's semantic sensor) |
//! | `semantic_class` | uint8 (H, W) | the mpcat40 class per pixel (sasra's key) |
//! | `instruction` | int64 (200,) | the tokens, zero-padded (after VLN-CE's `extract_instruction_tokens`) |
//! | `shortest_path_sensor` | float32 (1,) | the expert's next action (STOP where it has none) |
//! | `progress` | float32 (1,) | VLN-CE's `VLNOracleProgressSensor` (not in `evaluate`'s batches) |
//! | `globalgps` | float32 (3,) | the agent's position (VLN-CE's `GlobalGPSSensor`, 3-D) |
//! | `heading` | float32 (1,) | habitat's `HeadingSensor`, radians |
//!
//! Images of a sensor that is off are absent. A single environment's arrays take the rendered
//! buffers over without a copy; batched arrays are one copy into the stacked buffer.

use numpy::ndarray::{Array, IxDyn};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sasra_env::Observations;
use sasra_eval::Stepper;

/// Tokens per instruction, zero-padded or cut (R2R_VLNCE_v1-3_preprocessed's length).
pub const INSTRUCTION_LENGTH: usize = 200;

/// One environment's observations, made without the GIL.
#[derive(Debug)]
pub struct ObsData {
    pub obs: Observations,
    pub instruction: Vec<i64>,
    pub expert: f32,
    pub progress: Option<f32>,
    pub gps: [f32; 3],
    pub heading: f32,
}

impl ObsData {
    /// What `stepper`'s agent observes now; the images move out of the stepper.
    pub fn take(stepper: &mut Stepper) -> ObsData {
        let progress = stepper.progress() as f32;
        ObsData::new(stepper.take_observations(), Some(progress))
    }

    /// `obs` with `progress` (absent where the caller has no distance to the goal).
    pub fn new(obs: Observations, progress: Option<f32>) -> ObsData {
        let mut instruction: Vec<i64> = obs
            .instruction_tokens
            .iter()
            .take(INSTRUCTION_LENGTH)
            .map(|&t| i64::from(t))
            .collect();
        instruction.resize(INSTRUCTION_LENGTH, 0);
        ObsData {
            instruction,
            expert: obs.expert_action.index() as f32,
            progress,
            gps: obs.pose.position.to_array(),
            heading: sasra_eval::heading_rad(&obs.pose) as f32,
            obs,
        }
    }

    /// The dict of one environment, its buffers handed to numpy without a copy.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        let (rp, dp) = (
            self.obs.rgb_size_px as usize,
            self.obs.depth_size_px as usize,
        );
        let o = self.obs;
        if !o.rgb.is_empty() {
            d.set_item("rgb", array(py, o.rgb, &[rp, rp, 3])?)?;
        }
        if !o.depth.is_empty() {
            d.set_item("depth", array(py, o.depth, &[dp, dp, 1])?)?;
        }
        if !o.instance.is_empty() {
            d.set_item("semantic", array(py, o.instance, &[dp, dp])?)?;
            d.set_item("semantic_class", array(py, o.semantic, &[dp, dp])?)?;
        }
        d.set_item(
            "instruction",
            array(py, self.instruction, &[INSTRUCTION_LENGTH])?,
        )?;
        d.set_item("shortest_path_sensor", array(py, vec![self.expert], &[1])?)?;
        if let Some(p) = self.progress {
            d.set_item("progress", array(py, vec![p], &[1])?)?;
        }
        d.set_item("globalgps", array(py, self.gps.to_vec(), &[3])?)?;
        d.set_item("heading", array(py, vec![self.heading], &[1])?)?;
        Ok(d)
    }
}

/// The observations of several environments stacked: every key's array gains a first axis.
pub fn batched_dict<'py>(py: Python<'py>, items: Vec<ObsData>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = items.len();
    let Some(first) = items.first() else {
        return Ok(d);
    };
    let (rp, dp) = (
        first.obs.rgb_size_px as usize,
        first.obs.depth_size_px as usize,
    );
    let (has_rgb, has_depth, has_sem) = (
        !first.obs.rgb.is_empty(),
        !first.obs.depth.is_empty(),
        !first.obs.instance.is_empty(),
    );
    if has_rgb {
        let v = concat(&items, |o| &o.obs.rgb);
        d.set_item("rgb", array(py, v, &[n, rp, rp, 3])?)?;
    }
    if has_depth {
        let v = concat(&items, |o| &o.obs.depth);
        d.set_item("depth", array(py, v, &[n, dp, dp, 1])?)?;
    }
    if has_sem {
        let v = concat(&items, |o| &o.obs.instance);
        d.set_item("semantic", array(py, v, &[n, dp, dp])?)?;
        let v = concat(&items, |o| &o.obs.semantic);
        d.set_item("semantic_class", array(py, v, &[n, dp, dp])?)?;
    }
    let v = concat(&items, |o| &o.instruction);
    d.set_item("instruction", array(py, v, &[n, INSTRUCTION_LENGTH])?)?;
    let v: Vec<f32> = items.iter().map(|o| o.expert).collect();
    d.set_item("shortest_path_sensor", array(py, v, &[n, 1])?)?;
    if let Some(v) = items
        .iter()
        .map(|o| o.progress)
        .collect::<Option<Vec<f32>>>()
    {
        d.set_item("progress", array(py, v, &[n, 1])?)?;
    }
    let v: Vec<f32> = items.iter().flat_map(|o| o.gps).collect();
    d.set_item("globalgps", array(py, v, &[n, 3])?)?;
    let v: Vec<f32> = items.iter().map(|o| o.heading).collect();
    d.set_item("heading", array(py, v, &[n, 1])?)?;
    Ok(d)
}

fn concat<T: Copy>(items: &[ObsData], field: impl Fn(&ObsData) -> &Vec<T>) -> Vec<T> {
    let mut out = Vec::with_capacity(items.iter().map(|o| field(o).len()).sum());
    for o in items {
        out.extend_from_slice(field(o));
    }
    out
}

/// `v` as a numpy array of `shape`, its buffer moved, not copied.
fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(IxDyn(shape), v).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("observation of shape {shape:?}: {e}"))
    })?;
    Ok(a.into_pyarray(py).into_any())
}
