//! habitat's `Env` and `VectorEnv` over a sasra split. Each environment walks its own list of
//! the split's episodes in file order and starts again at the first after the last (habitat's
//! iterator without shuffling, VLN-CE's evaluation setting); a `VectorEnv` of n gives
//! environment i the episodes whose file index is i mod n. Every step of a `VectorEnv` runs
//! its environments in Rust threads with the GIL released.

use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rayon::prelude::*;
use sasra_env::{Action, SensorSet};
use sasra_eval::{EvalError, OpenSplit, Stepper};
use sasra_metrics::EpisodeMetrics;
use std::path::PathBuf;
use std::sync::Arc;

use crate::config::{env_config, open_split};
use crate::episode::Episode;
use crate::obs::{batched_dict, ObsData};
use crate::sasra_err;

/// One environment: its episodes, where it is in them, and the episode it runs.
#[derive(Debug)]
struct Slot {
    split: Arc<OpenSplit>,
    sensors: SensorSet,
    /// The split indices this environment runs, in order.
    order: Vec<usize>,
    /// Position in `order` of the next episode `reset` starts.
    next: usize,
    stepper: Option<Stepper>,
}

/// What one step of one environment gives back.
#[derive(Debug)]
struct Stepped {
    obs: ObsData,
    done: bool,
    /// VLN-CE's `info`, when asked for.
    metrics: Option<EpisodeMetrics>,
}

impl Slot {
    fn reset(&mut self) -> Result<ObsData, EvalError> {
        let index = self.order[self.next % self.order.len()];
        self.next = (self.next + 1) % self.order.len();
        self.start(index)
    }

    /// Starts the split's episode `index`, whatever the order says.
    fn start(&mut self, index: usize) -> Result<ObsData, EvalError> {
        let mut stepper = Stepper::start(&self.split, index, self.sensors)?;
        let obs = ObsData::take(&mut stepper);
        self.stepper = Some(stepper);
        Ok(obs)
    }

    fn stepper(&mut self) -> PyResult<&mut Stepper> {
        self.stepper
            .as_mut()
            .ok_or_else(|| sasra_err("step before reset: call reset() first"))
    }

    /// One action; with `auto_reset` a finished episode is followed by the next one's reset,
    /// whose observations are returned with the finished episode's metrics (habitat's rule).
    ///
    /// The metrics (nDTW over the whole path so far) are computed when the episode ends, and
    /// at every step only if `every_step`.
    fn step(&mut self, action: Action, auto_reset: bool, every_step: bool) -> PyResult<Stepped> {
        let stepper = self.stepper()?;
        stepper.step(action).map_err(sasra_err)?;
        let done = stepper.done();
        let metrics = if every_step || done {
            Some(stepper.metrics().map_err(sasra_err)?)
        } else {
            None
        };
        let obs = if done && auto_reset {
            self.reset().map_err(sasra_err)?
        } else {
            ObsData::take(self.stepper()?)
        };
        Ok(Stepped { obs, done, metrics })
    }

    fn episode_over(&self) -> bool {
        self.stepper.as_ref().is_some_and(Stepper::done)
    }

    fn current_episode(&self, py: Python<'_>) -> PyResult<Option<Episode>> {
        self.stepper
            .as_ref()
            .map(|s| Episode::new(py, s.episode(), s.index()))
            .transpose()
    }

    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.stepper {
            None => Ok(PyDict::new(py)),
            Some(s) => metrics_dict(py, &s.metrics().map_err(sasra_err)?),
        }
    }
}

/// VLN-CE's `info`: every metric under its measure's key.
fn metrics_dict<'py>(py: Python<'py>, m: &EpisodeMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in EpisodeMetrics::KEYS.iter().zip(m.values()) {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Habitat's action names, by index.
pub const ACTION_NAMES: [&str; 4] = ["STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT"];

/// The metrics as `info`, `{}` where none were computed.
fn info_dict<'py>(py: Python<'py>, m: Option<&EpisodeMetrics>) -> PyResult<Bound<'py, PyDict>> {
    m.map_or_else(|| Ok(PyDict::new(py)), |m| metrics_dict(py, m))
}

/// An action as habitat takes it: an int 0..=3, a name (`"STOP"`, `"MOVE_FORWARD"`,
/// `"TURN_LEFT"`, `"TURN_RIGHT"`), or a dict `{"action": ...}` of either.
fn action(a: &Bound<'_, PyAny>) -> PyResult<Action> {
    if let Ok(d) = a.cast::<PyDict>() {
        let inner = d
            .get_item("action")?
            .ok_or_else(|| PyValueError::new_err("action dict without an \"action\" key"))?;
        return action(&inner);
    }
    if let Ok(name) = a.extract::<String>() {
        let names = ACTION_NAMES;
        return names
            .iter()
            .position(|n| n.eq_ignore_ascii_case(&name))
            .and_then(Action::from_index)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "unknown action {name:?}; expected one of {names:?}"
                ))
            });
    }
    let i: i64 = a.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "action {}: expected an int 0..=3, an action name or {{\"action\": ...}}",
            a.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        ))
    })?;
    usize::try_from(i)
        .ok()
        .and_then(Action::from_index)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "action {i}: expected 0 (STOP), 1 (MOVE_FORWARD), 2 (TURN_LEFT) or 3 (TURN_RIGHT)"
            ))
        })
}

/// habitat's `Env` over one split: `reset()` starts the next episode in file order (after the
/// last, the first again), `step(action)` acts, `episode_over` and `get_metrics()` say how it
/// went, with VLN-CE's metric keys.
///
/// `config` is a dict of sasra's `EnvConfig` fields (`rgb_size_px`, `depth_size_px`,
/// `hfov_deg`, `max_depth_m`, `max_steps`, `success_distance_m`, `motion`, `nav`, `expert`),
/// VLN-CE's values where absent; `sensors` names the cameras rendered (default all three).
#[pyclass(module = "sasra")]
#[derive(Debug)]
pub struct Env {
    slot: Slot,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (split, scenes, *, gt=None, config=None, sensors=None, episodes=None))]
    fn new(
        py: Python<'_>,
        split: PathBuf,
        scenes: PathBuf,
        gt: Option<PathBuf>,
        config: Option<&Bound<'_, PyDict>>,
        sensors: Option<Vec<String>>,
        episodes: Option<Vec<usize>>,
    ) -> PyResult<Env> {
        let cfg = env_config(config, sensors)?;
        let sensors = cfg.sensors;
        let split = open_split(py, split, scenes, gt, cfg)?;
        let all = split.episodes().len();
        let order = match episodes {
            None => (0..all).collect(),
            Some(order) => {
                if order.is_empty() {
                    return Err(PyValueError::new_err(
                        "episodes: empty; expected indices into the split",
                    ));
                }
                if let Some(&bad) = order.iter().find(|&&i| i >= all) {
                    return Err(PyIndexError::new_err(format!(
                        "episodes: index {bad} past the split's {all} episodes"
                    )));
                }
                order
            }
        };
        Ok(Env {
            slot: Slot {
                split,
                sensors,
                order,
                next: 0,
                stepper: None,
            },
        })
    }

    /// Starts the next episode, or the split's episode `episode_index` (file order; the
    /// order then goes on after it); its observations.
    #[pyo3(signature = (*, episode_index=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        episode_index: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some(i) = episode_index {
            let all = self.slot.split.episodes().len();
            if i >= all {
                return Err(PyIndexError::new_err(format!(
                    "episode_index {i}: the split has {all} episodes"
                )));
            }
            // Start i now; a later reset() goes on with i's successor in this env's order.
            let slot = &mut self.slot;
            let at = slot.order.iter().position(|&o| o == i);
            let obs = py.detach(|| slot.start(i).map_err(|e| e.to_string()));
            if let Some(p) = at {
                self.slot.next = (p + 1) % self.slot.order.len();
            }
            return obs.map_err(sasra_err)?.into_dict(py);
        }
        let slot = &mut self.slot;
        let obs = py.detach(|| slot.reset().map_err(|e| e.to_string()));
        obs.map_err(sasra_err)?.into_dict(py)
    }

    /// Takes `action` (an int, a name or `{"action": ...}`); the observations after it.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let a = self::action(action)?;
        let slot = &mut self.slot;
        let stepped = py.detach(|| slot.step(a, false, false));
        stepped?.obs.into_dict(py)
    }

    /// STOP was called or the action cap reached.
    #[getter]
    fn episode_over(&self) -> bool {
        self.slot.episode_over()
    }

    /// VLN-CE's metrics of the episode so far (success needs STOP); `{}` before `reset`.
    fn get_metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.slot.metrics(py)
    }

    /// The running episode, or None before the first `reset`.
    #[getter]
    fn current_episode(&self, py: Python<'_>) -> PyResult<Option<Episode>> {
        self.slot.current_episode(py)
    }

    /// Every episode this environment runs, in its order.
    #[getter]
    fn episodes(&self, py: Python<'_>) -> PyResult<Vec<Episode>> {
        let eps = self.slot.split.episodes();
        self.slot
            .order
            .iter()
            .map(|&i| Episode::new(py, &eps[i], i))
            .collect()
    }

    #[getter]
    fn number_of_episodes(&self) -> usize {
        self.slot.order.len()
    }

    /// habitat's `Env.seed`: sasra's simulator has no randomness (the same actions give the same
    /// observations), so any seed makes the next `reset()` start the order again at its first
    /// episode; the running episode goes on.
    fn seed(&mut self, seed: u64) {
        let _ = seed;
        self.slot.next = 0;
    }

    /// The episode's leaderboard entries so far: VLN-CE's `{position, heading, stop}` per step.
    fn get_predictions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let steps = match &self.slot.stepper {
            None => Vec::new(),
            Some(s) => s.predictions(),
        };
        let out = PyList::empty(py);
        for p in steps {
            let d = PyDict::new(py);
            d.set_item("position", p.position)?;
            d.set_item("heading", p.heading)?;
            d.set_item("stop", p.stop)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The episode's `episodes.jsonl` line, as `sasra eval` writes it (a JSON string).
    fn episode_line(&self) -> PyResult<String> {
        let s = self
            .slot
            .stepper
            .as_ref()
            .ok_or_else(|| sasra_err("no episode: call reset() first"))?;
        let line = s.line().map_err(sasra_err)?;
        serde_json::to_string(&line).map_err(sasra_err)
    }

    fn close(&mut self) {
        self.slot.stepper = None;
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _ty: Option<&Bound<'_, PyAny>>,
        _value: Option<&Bound<'_, PyAny>>,
        _tb: Option<&Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}

/// habitat's `VectorEnv` with VLN-CE's method names, over one split: environment i runs the
/// episodes whose file index is i mod `num_envs`. `step` acts in every running environment at
/// once, in Rust threads with the GIL released, and returns habitat's list of `(observations,
/// reward, done, info)` (reward 0, info the metrics, as VLN-CE's `VLNCEDaggerEnv`), or with
/// `batched=True` one dict of stacked arrays, an array of rewards, one of dones and the list
/// of infos. With `auto_reset_done` (habitat's default) a finished environment starts its next
/// episode at once and returns that episode's first observations with the finished one's
/// info; VLN-CE evaluates with it off, calling `reset_at`. The info of a step is habitat's, every
/// metric so far; nDTW over the whole path costs tens of microseconds a step, so
/// `info_every_step=False` computes it only at an episode's end (the steps before give `{}`),
/// which is all VLN-CE's trainers read.
#[pyclass(module = "sasra")]
#[derive(Debug)]
pub struct VectorEnv {
    slots: Vec<Slot>,
    /// Slots not paused, in order: index i of every method is `active[i]`.
    active: Vec<usize>,
    auto_reset_done: bool,
    batched: bool,
    info_every_step: bool,
}

impl VectorEnv {
    fn slot_index(&self, i: usize) -> PyResult<usize> {
        self.active.get(i).copied().ok_or_else(|| {
            PyIndexError::new_err(format!(
                "environment {i}: only {} running",
                self.active.len()
            ))
        })
    }

    fn obs_out<'py>(&self, py: Python<'py>, obs: Vec<ObsData>) -> PyResult<Bound<'py, PyAny>> {
        if self.batched {
            return Ok(batched_dict(py, obs)?.into_any());
        }
        let dicts = obs
            .into_iter()
            .map(|o| o.into_dict(py))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyList::new(py, dicts)?.into_any())
    }
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (split, scenes, num_envs, *, gt=None, config=None, sensors=None, auto_reset_done=true, batched=false, info_every_step=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        split: PathBuf,
        scenes: PathBuf,
        num_envs: usize,
        gt: Option<PathBuf>,
        config: Option<&Bound<'_, PyDict>>,
        sensors: Option<Vec<String>>,
        auto_reset_done: bool,
        batched: bool,
        info_every_step: bool,
    ) -> PyResult<VectorEnv> {
        let cfg = env_config(config, sensors)?;
        let sensors = cfg.sensors;
        let split = open_split(py, split, scenes, gt, cfg)?;
        let all = split.episodes().len();
        if num_envs == 0 || num_envs > all {
            return Err(PyValueError::new_err(format!(
                "num_envs {num_envs}: expected 1 to the split's {all} episodes"
            )));
        }
        let slots = (0..num_envs)
            .map(|i| Slot {
                split: Arc::clone(&split),
                sensors,
                order: (i..all).step_by(num_envs).collect(),
                next: 0,
                stepper: None,
            })
            .collect();
        Ok(VectorEnv {
            slots,
            active: (0..num_envs).collect(),
            auto_reset_done,
            batched,
            info_every_step,
        })
    }

    /// Environments still running (not paused).
    #[getter]
    fn num_envs(&self) -> usize {
        self.active.len()
    }

    /// Episodes of each running environment.
    #[getter]
    fn number_of_episodes(&self) -> Vec<usize> {
        self.active
            .iter()
            .map(|&s| self.slots[s].order.len())
            .collect()
    }

    fn count_episodes(&self) -> Vec<usize> {
        self.number_of_episodes()
    }

    /// Starts the next episode in every running environment; their observations.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let active = &self.active;
        let slots = &mut self.slots;
        let obs = py.detach(|| {
            slots
                .par_iter_mut()
                .enumerate()
                .filter(|(i, _)| active.contains(i))
                .map(|(_, s)| s.reset().map_err(|e| e.to_string()))
                .collect::<Result<Vec<_>, _>>()
        });
        self.obs_out(py, obs.map_err(sasra_err)?)
    }

    /// Starts the next episode of environment `index`: `[observations]`, as habitat's.
    fn reset_at<'py>(&mut self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyAny>> {
        let s = self.slot_index(index)?;
        let slot = &mut self.slots[s];
        let obs = py.detach(|| slot.reset().map_err(|e| e.to_string()));
        self.obs_out(py, vec![obs.map_err(sasra_err)?])
    }

    /// One action per running environment, taken at once.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let actions: Vec<Action> = actions
            .try_iter()?
            .map(|a| action(&a?))
            .collect::<PyResult<_>>()?;
        if actions.len() != self.active.len() {
            return Err(PyValueError::new_err(format!(
                "{} actions for {} running environments",
                actions.len(),
                self.active.len()
            )));
        }
        let (auto, every) = (self.auto_reset_done, self.info_every_step);
        let mut by_slot: Vec<Option<Action>> = vec![None; self.slots.len()];
        for (&s, &a) in self.active.iter().zip(&actions) {
            by_slot[s] = Some(a);
        }
        let slots = &mut self.slots;
        let stepped = py.detach(|| {
            slots
                .par_iter_mut()
                .zip(by_slot)
                .filter_map(|(slot, a)| a.map(|a| (slot, a)))
                .map(|(slot, a)| slot.step(a, auto, every))
                .collect::<Vec<PyResult<Stepped>>>()
        });
        let stepped = stepped.into_iter().collect::<PyResult<Vec<_>>>()?;
        self.step_out(py, stepped)
    }

    /// One action in environment `index` alone: its `(observations, reward, done, info)`.
    fn step_at<'py>(
        &mut self,
        py: Python<'py>,
        index: usize,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = self.slot_index(index)?;
        let a = self::action(action)?;
        let auto = self.auto_reset_done;
        let slot = &mut self.slots[s];
        let every = self.info_every_step;
        let stepped = py.detach(|| slot.step(a, auto, every))?;
        Ok(step_tuple(py, stepped)?.into_any())
    }

    /// Stops stepping environment `index`; later indices move down by one (habitat's rule).
    fn pause_at(&mut self, index: usize) -> PyResult<()> {
        self.slot_index(index)?;
        self.active.remove(index);
        Ok(())
    }

    /// Every paused environment runs again, where it was.
    fn resume_all(&mut self) {
        self.active = (0..self.slots.len()).collect();
    }

    /// The episode each running environment is on (None before its first reset).
    fn current_episodes(&self, py: Python<'_>) -> PyResult<Vec<Option<Episode>>> {
        self.active
            .iter()
            .map(|&s| self.slots[s].current_episode(py))
            .collect()
    }

    fn episode_over(&self) -> Vec<bool> {
        self.active
            .iter()
            .map(|&s| self.slots[s].episode_over())
            .collect()
    }

    fn get_metrics<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.active
            .iter()
            .map(|&s| self.slots[s].metrics(py))
            .collect()
    }

    /// habitat's `call_at` for the environment methods VLN-CE calls: `get_info` and
    /// `get_metrics` (the metrics), `episode_over`, `current_episode`.
    #[pyo3(signature = (index, function_name, function_args=None))]
    fn call_at<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        function_name: &str,
        function_args: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = function_args;
        let slot = &self.slots[self.slot_index(index)?];
        match function_name {
            "get_info" | "get_metrics" => Ok(slot.metrics(py)?.into_any()),
            "episode_over" => Ok(slot.episode_over().into_pyobject(py)?.to_owned().into_any()),
            "current_episode" => Ok(slot.current_episode(py)?.into_pyobject(py)?.into_any()),
            other => Err(PyValueError::new_err(format!(
                "call_at: unknown function {other:?}; expected get_info, get_metrics, episode_over or current_episode"
            ))),
        }
    }

    /// `call_at` for every running environment, `function_names[i]` in environment i.
    #[pyo3(signature = (function_names, function_args_list=None))]
    fn call<'py>(
        &self,
        py: Python<'py>,
        function_names: Vec<String>,
        function_args_list: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let _ = function_args_list;
        function_names
            .iter()
            .enumerate()
            .map(|(i, name)| self.call_at(py, i, name, None))
            .collect()
    }

    fn close(&mut self) {
        for s in &mut self.slots {
            s.stepper = None;
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _ty: Option<&Bound<'_, PyAny>>,
        _value: Option<&Bound<'_, PyAny>>,
        _tb: Option<&Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}

impl VectorEnv {
    fn step_out<'py>(&self, py: Python<'py>, stepped: Vec<Stepped>) -> PyResult<Bound<'py, PyAny>> {
        if !self.batched {
            let items = stepped
                .into_iter()
                .map(|s| step_tuple(py, s))
                .collect::<PyResult<Vec<_>>>()?;
            return Ok(PyList::new(py, items)?.into_any());
        }
        let infos = stepped
            .iter()
            .map(|s| info_dict(py, s.metrics.as_ref()))
            .collect::<PyResult<Vec<_>>>()?;
        let dones: Vec<bool> = stepped.iter().map(|s| s.done).collect();
        let obs: Vec<ObsData> = stepped.into_iter().map(|s| s.obs).collect();
        let rewards = numpy::PyArray1::<f32>::zeros(py, dones.len(), false);
        let out = (
            batched_dict(py, obs)?,
            rewards,
            numpy::PyArray1::from_vec(py, dones),
            PyList::new(py, infos)?,
        );
        Ok(out.into_pyobject(py)?.into_any())
    }
}

/// habitat's `(observations, reward, done, info)` of one environment.
fn step_tuple(py: Python<'_>, s: Stepped) -> PyResult<Bound<'_, PyTuple>> {
    let info = info_dict(py, s.metrics.as_ref())?;
    PyTuple::new(
        py,
        [
            s.obs.into_dict(py)?.into_any(),
            0.0f32.into_pyobject(py)?.into_any(),
            s.done.into_pyobject(py)?.to_owned().into_any(),
            info.into_any(),
        ],
    )
}
