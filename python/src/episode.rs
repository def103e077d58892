//! `current_episode` as VLN-CE reads it: `.episode_id`, `.scene_id`, `.trajectory_id`,
//! `.instruction.instruction_text`, `.goals`, `.reference_path`, `.info`.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sasra_eval::SplitEpisode;

/// One episode of the split, with habitat's `VLNEpisode` attribute names.
#[pyclass(module = "sasra", frozen, get_all, skip_from_py_object)]
#[derive(Debug)]
pub struct Episode {
    pub episode_id: u64,
    pub scene_id: String,
    pub trajectory_id: u64,
    /// `[x, y, z]`.
    pub start_position: [f32; 3],
    /// `[x, y, z, w]`, as the file writes it.
    pub start_rotation: [f32; 4],
    /// The goal's `[x, y, z]` (VLN-CE's `goals[0].position`).
    pub goal_position: [f32; 3],
    pub reference_path: Vec<[f64; 3]>,
    pub instruction: Py<Instruction>,
    /// `info.geodesic_distance` of the file, if it has one.
    pub geodesic_distance: Option<f64>,
    /// Index of the episode in its split's file order.
    pub index: usize,
}

/// habitat's `InstructionData`.
#[pyclass(module = "sasra", frozen, get_all, skip_from_py_object)]
#[derive(Debug)]
pub struct Instruction {
    pub instruction_text: String,
    pub instruction_tokens: Vec<u32>,
}

#[pymethods]
impl Episode {
    /// habitat's `goals`: a list of one dict with `position` and `radius` (None, as R2R-CE's).
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let goal = PyDict::new(py);
        goal.set_item("position", self.goal_position)?;
        goal.set_item("radius", py.None())?;
        Ok(vec![goal])
    }

    /// habitat's `info`: `{"geodesic_distance": ...}` when the file had it.
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let info = PyDict::new(py);
        if let Some(d) = self.geodesic_distance {
            info.set_item("geodesic_distance", d)?;
        }
        Ok(info)
    }

    fn __repr__(&self) -> String {
        format!(
            "Episode(episode_id={}, scene_id={:?}, trajectory_id={})",
            self.episode_id, self.scene_id, self.trajectory_id
        )
    }
}

impl Episode {
    pub fn new(py: Python<'_>, e: &SplitEpisode, index: usize) -> PyResult<Episode> {
        let s = &e.spec;
        let r = s.start.rotation;
        Ok(Episode {
            episode_id: s.episode_id,
            scene_id: s.scene_id.clone(),
            trajectory_id: e.trajectory_id,
            start_position: s.start.position.to_array(),
            start_rotation: [r.x, r.y, r.z, r.w],
            goal_position: s.goal.to_array(),
            reference_path: e.reference_path.clone(),
            instruction: Py::new(
                py,
                Instruction {
                    instruction_text: s.instruction_text.clone(),
                    instruction_tokens: s.instruction_tokens.clone(),
                },
            )?,
            geodesic_distance: e.file_geodesic_m,
            index,
        })
    }
}
