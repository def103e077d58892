//! The benchmark and the judge from Python: generating a benchmark, evaluating a built-in
//! agent or a Python policy into `sasra eval`'s files (`stats.json`, `episodes.jsonl`,
//! `predictions.json`, resumable from the journal), and VLN-CE's episode files read and
//! written through sasra's checked types. Structured results cross as JSON text;
//! `sasra/__init__.py` turns them into dicts.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sasra_env::{Action, EpisodeSpec, Observations, SensorSet};
use sasra_eval::{
    evaluate, evaluate_batched, AgentKind, BatchAgentFactory, BatchPolicy, EvalOptions,
    SplitEpisode,
};
use sasra_metrics::MetricsConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::config::{env_config, open_split};
use crate::episode::Episode;
use crate::obs::{batched_dict, ObsData};
use crate::sasra_err;

/// Generates a benchmark (`preset` "tiny" or "paper", or a dict of `PresetConfig` fields) into
/// `out`, as `sasra generate` does; its summary as JSON.
#[pyfunction]
#[pyo3(signature = (out, preset=None, seed=0))]
pub fn generate_benchmark(
    py: Python<'_>,
    out: PathBuf,
    preset: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<String> {
    let cfg = match preset {
        None => sasra_episodes::Preset::Tiny.config(),
        Some(p) => {
            let json: String = py.import("json")?.call_method1("dumps", (p,))?.extract()?;
            match serde_json::from_str::<sasra_episodes::Preset>(&json) {
                Ok(named) => named.config(),
                Err(_) => serde_json::from_str::<sasra_episodes::PresetConfig>(&json).map_err(
                    |e| sasra_err(format!("preset: {e}; expected \"tiny\", \"paper\" or a dict of PresetConfig fields")),
                )?,
            }
        }
    };
    let summary = py
        .detach(|| {
            sasra_episodes::generate_benchmark(&cfg, seed, &out, &|_, _, _| {})
                .map_err(|e| e.to_string())
        })
        .map_err(sasra_err)?;
    serde_json::to_string(&summary).map_err(sasra_err)
}

fn options(
    split: &Path,
    scenes: PathBuf,
    out: PathBuf,
    gt: Option<PathBuf>,
    env: sasra_env::EnvConfig,
    seed: u64,
    agent: Arc<dyn sasra_eval::AgentFactory>,
) -> PyResult<EvalOptions> {
    Ok(EvalOptions {
        split_file: sasra_data::resolve_split(split).map_err(sasra_err)?,
        gt_file: gt,
        scenes_dir: scenes,
        agent,
        seed,
        out_dir: out,
        env,
        metrics: MetricsConfig::default(),
        render_all: false,
        shard: None,
    })
}

/// Evaluates a built-in agent (`random`, `forward`, `oracle`) as `sasra eval --agent` does,
/// with the same files in `out`; the stats as JSON.
#[pyfunction]
#[pyo3(signature = (agent, split, scenes, out, *, gt=None, config=None, seed=0))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_builtin(
    py: Python<'_>,
    agent: &str,
    split: PathBuf,
    scenes: PathBuf,
    out: PathBuf,
    gt: Option<PathBuf>,
    config: Option<&Bound<'_, PyDict>>,
    seed: u64,
) -> PyResult<String> {
    let kind = AgentKind::from_name(agent).map_err(sasra_err)?;
    let env = env_config(config, None)?;
    let opts = options(&split, scenes, out, gt, env, seed, Arc::new(kind))?;
    let stats = py
        .detach(|| evaluate(&opts, &|_, _| {}).map_err(|e| e.to_string()))
        .map_err(sasra_err)?;
    serde_json::to_string(&stats).map_err(sasra_err)
}

/// Evaluates a Python policy on every episode of the split, `batch` episodes side by side in
/// file order (as `sasra eval --batch` runs a learned agent), into `sasra eval`'s files.
///
/// `policy(observations, slots)` gets one dict of stacked arrays for the running episodes and
/// their slots (ascending ints in `0..batch`, a subset of the previous call's) and returns one
/// action per slot. If it has a `start(episodes)` method, that is called with each wave's
/// episodes first. An exception raised by the policy stops the evaluation and is raised again
/// here; episodes finished before it stay in the journal, and the same call resumes.
#[pyfunction]
#[pyo3(signature = (policy, split, scenes, out, *, gt=None, config=None, sensors=None, batch=8, seed=0, name="python".to_owned()))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_policy(
    py: Python<'_>,
    policy: Py<PyAny>,
    split: PathBuf,
    scenes: PathBuf,
    out: PathBuf,
    gt: Option<PathBuf>,
    config: Option<&Bound<'_, PyDict>>,
    sensors: Option<Vec<String>>,
    batch: usize,
    seed: u64,
    name: String,
) -> PyResult<String> {
    let env = env_config(config, sensors)?;
    let opened = open_split(py, split.clone(), scenes.clone(), gt.clone(), env.clone())?;
    let factory = Arc::new(PyPolicyFactory {
        name,
        sensors: env.sensors,
        policy,
        episodes: Arc::new(
            opened
                .episodes()
                .iter()
                .enumerate()
                .map(|(i, e)| (e.spec.episode_id, (i, e.clone())))
                .collect(),
        ),
        raised: Arc::new(Mutex::new(None)),
    });
    let raised = Arc::clone(&factory.raised);
    let opts = options(
        &split,
        scenes,
        out,
        gt,
        env,
        seed,
        // evaluate_batched takes its agent from `factory`; this field is not read.
        Arc::new(AgentKind::Oracle),
    )?;
    let result = py
        .detach(|| evaluate_batched(&opts, factory, batch, &|_, _| {}).map_err(|e| e.to_string()));
    if let Some(err) = raised.lock().unwrap_or_else(|e| e.into_inner()).take() {
        return Err(err);
    }
    serde_json::to_string(&result.map_err(sasra_err)?).map_err(sasra_err)
}

type Episodes = Arc<BTreeMap<u64, (usize, SplitEpisode)>>;

/// A Python callable as the evaluator's batch agent.
#[derive(Debug)]
struct PyPolicyFactory {
    name: String,
    sensors: SensorSet,
    policy: Py<PyAny>,
    episodes: Episodes,
    /// The first exception the policy raised, to be raised again by `evaluate_policy`.
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl BatchAgentFactory for PyPolicyFactory {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn build(&self, _seed: u64, _batch: usize) -> Result<Box<dyn BatchPolicy + Send>, String> {
        Ok(Box::new(PyPolicy {
            sensors: self.sensors,
            policy: Python::attach(|py| self.policy.clone_ref(py)),
            episodes: Arc::clone(&self.episodes),
            raised: Arc::clone(&self.raised),
        }))
    }
}

#[derive(Debug)]
struct PyPolicy {
    sensors: SensorSet,
    policy: Py<PyAny>,
    episodes: Episodes,
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl PyPolicy {
    /// Keeps `err` to raise after the evaluation, and stops the evaluation with its text.
    fn fail(&self, py: Python<'_>, err: PyErr) -> String {
        let text = err.value(py).to_string();
        let mut kept = self.raised.lock().unwrap_or_else(|e| e.into_inner());
        kept.get_or_insert(err);
        format!("the Python policy raised: {text}")
    }
}

impl BatchPolicy for PyPolicy {
    fn sensors(&self) -> SensorSet {
        self.sensors
    }

    fn start(&mut self, episodes: &[&EpisodeSpec]) -> Result<(), String> {
        Python::attach(|py| {
            let policy = self.policy.bind(py);
            if !policy.hasattr("start").unwrap_or(false) {
                return Ok(());
            }
            let eps = episodes
                .iter()
                .map(|s| {
                    let (i, e) = &self.episodes[&s.episode_id];
                    Episode::new(py, e, *i)
                })
                .collect::<PyResult<Vec<_>>>()
                .map_err(|e| self.fail(py, e))?;
            policy
                .call_method1("start", (eps,))
                .map(drop)
                .map_err(|e| self.fail(py, e))
        })
    }

    fn act(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<Action>, String> {
        let items: Vec<ObsData> = observations
            .iter()
            .map(|o| ObsData::new((*o).clone(), None))
            .collect();
        Python::attach(|py| {
            let batch = batched_dict(py, items).map_err(|e| self.fail(py, e))?;
            let answer = self
                .policy
                .bind(py)
                .call1((batch, slots.to_vec()))
                .map_err(|e| self.fail(py, e))?;
            let mut actions = Vec::with_capacity(slots.len());
            for a in answer.try_iter().map_err(|e| self.fail(py, e))? {
                let a = a.map_err(|e| self.fail(py, e))?;
                let i: i64 = a.extract().map_err(|e| self.fail(py, e))?;
                let action = usize::try_from(i)
                    .ok()
                    .and_then(Action::from_index)
                    .ok_or_else(|| format!("action {i}: expected 0 (STOP) to 3 (TURN_RIGHT)"))?;
                actions.push(action);
            }
            Ok(actions)
        })
    }
}

/// A VLN-CE `{split}.json.gz` as JSON text, after sasra's checks.
#[pyfunction]
pub fn read_dataset_json(path: PathBuf) -> PyResult<String> {
    let dataset = sasra_data::read_dataset(&path).map_err(sasra_err)?;
    serde_json::to_string(&dataset).map_err(sasra_err)
}

/// Writes the JSON text of a VLN-CE dataset to `path` (gzip), after the checks `read` makes:
/// nothing is written if a field is wrong.
#[pyfunction]
pub fn write_dataset_json(json: &str, path: PathBuf) -> PyResult<()> {
    let dataset = sasra_data::parse_dataset(&path, json).map_err(sasra_err)?;
    sasra_data::write_dataset(&dataset, &path).map_err(sasra_err)
}
