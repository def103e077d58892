//! One agent over one split: scenes loaded once each, episodes in parallel, results journalled
//! so a killed run resumes, final files in episode-id order so they do not depend on threads.

use rayon::prelude::*;
use sasra_data::{read_dataset, read_ground_truth, resolve_scene_existing, DataError};
use sasra_data::{Dataset, GroundTruth, GroundTruthMap};
use sasra_env::{rollout, Env, EnvConfig, EpisodeRecord, EpisodeSpec, SensorSet, World};
use sasra_metrics::{
    aggregate, episode_metrics, Aggregate, EpisodeMetrics, EpisodeTrace, MetricsConfig,
    MetricsError,
};
use sasra_scene::Scene;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use crate::output::{predictions, write_finals, EpisodeLine};
use crate::resume::{self, Fingerprint, Finished, Journal};
use crate::{episode_spec, AgentFactory, EvalError};

/// What to evaluate and where the results go.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// The split, `{split}.json.gz` in the VLN-CE format.
    pub split_file: PathBuf,
    /// The expert file; `None` means `{split}_gt.json.gz` beside the split.
    pub gt_file: Option<PathBuf>,
    /// The directory episode `scene_id`s are relative to.
    pub scenes_dir: PathBuf,
    /// Makes the agent of each episode: an [`crate::AgentKind`] or a learned agent.
    pub agent: Arc<dyn AgentFactory>,
    /// Seeds the random agents, per episode with the episode id.
    pub seed: u64,
    /// Where `stats.json`, `episodes.jsonl`, `predictions.json` and the journal go.
    pub out_dir: PathBuf,
    pub env: EnvConfig,
    pub metrics: MetricsConfig,
    /// Render every sensor even for a blind agent (the results do not change; only the time
    /// does), to measure evaluation with rendering on.
    pub render_all: bool,
    /// Evaluate only this part of the split (see [`crate::Shard`]); `None` for all of it.
    pub shard: Option<crate::Shard>,
}

/// Runs `opts.agent` on every episode of the split and writes the results into
/// `opts.out_dir`; `progress(done, total)` is called as episodes finish (from any thread).
///
/// d0 for SPL is our world's geodesic distance at the start (`distance_to_goal_m[0]`), not the
/// file's `info.geodesic_distance`, so SPL is measured with the same distances as NE and OS.
///
/// # Errors
/// An [`EvalError`] naming the file, scene or episode that stopped it. Episodes finished
/// before the error stay in the journal and are not run again.
pub fn evaluate(
    opts: &EvalOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Aggregate, EvalError> {
    let (specs, gt, gt_file) = load_split(opts)?;
    let specs: Vec<EpisodeSpec> = match opts.shard {
        None => specs,
        Some(shard) => specs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| shard.holds(*i))
            .map(|(_, s)| s)
            .collect(),
    };
    let (mut done, journal) = open_journal(opts, &specs, gt_file, opts.agent.identity())?;
    let pending: Vec<&EpisodeSpec> = specs
        .iter()
        .filter(|s| !done.contains_key(&s.episode_id))
        .collect();
    let worlds = load_worlds(&pending, &opts.scenes_dir, &opts.env)?;
    let (total, finished) = (specs.len(), AtomicUsize::new(done.len()));
    progress(done.len(), total);
    let fresh = pending
        .par_iter()
        .map(|spec| {
            let f = run_episode(spec, &worlds[&spec.scene_id], &gt[&spec.episode_id], opts)?;
            journal.append(&f)?;
            progress(finished.fetch_add(1, Ordering::SeqCst) + 1, total);
            Ok(f)
        })
        .collect::<Result<Vec<Finished>, EvalError>>()?;
    done.extend(fresh.into_iter().map(|f| (f.episode.episode_id, f)));
    finish(opts, done)
}

pub(crate) type Split = (Vec<EpisodeSpec>, GroundTruthMap, PathBuf);

/// Opens the journal of `opts.out_dir` under the fingerprint of these options with `agent` as
/// the agent's identity, and keeps the finished episodes that are in the split.
pub(crate) fn open_journal(
    opts: &EvalOptions,
    specs: &[EpisodeSpec],
    gt_file: PathBuf,
    agent: serde_json::Value,
) -> Result<(BTreeMap<u64, Finished>, Journal), EvalError> {
    let fp = Fingerprint {
        split_file: opts.split_file.clone(),
        split_fnv1a: resume::file_digest(&opts.split_file)?,
        gt_fnv1a: resume::file_digest(&gt_file)?,
        gt_file,
        agent,
        seed: opts.seed,
        env: opts.env.clone(),
        metrics: opts.metrics,
        shard: opts.shard,
    };
    let (mut done, journal) = resume::open(&opts.out_dir, &fp)?;
    let in_split: BTreeSet<u64> = specs.iter().map(|s| s.episode_id).collect();
    done.retain(|id, _| in_split.contains(id));
    Ok((done, journal))
}

pub(crate) fn load_split(opts: &EvalOptions) -> Result<Split, EvalError> {
    let (_, specs, gt, gt_path) = read_split(&opts.split_file, opts.gt_file.as_deref())?;
    Ok((specs, gt, gt_path))
}

/// The split's file, its episodes as the environment runs them and its ground truth (with the
/// ground truth's path), every episode checked to have a goal and a ground-truth entry.
pub(crate) fn read_split(
    split_file: &Path,
    gt_file: Option<&Path>,
) -> Result<(Dataset, Vec<EpisodeSpec>, GroundTruthMap, PathBuf), EvalError> {
    let dataset = read_dataset(split_file)?;
    if dataset.episodes.is_empty() {
        return Err(EvalError::NoEpisodes {
            path: split_file.to_path_buf(),
        });
    }
    let gt_path = gt_file
        .map(Path::to_path_buf)
        .unwrap_or_else(|| sasra_data::ground_truth_path(split_file));
    if !gt_path.is_file() {
        return Err(EvalError::GroundTruthMissing { path: gt_path });
    }
    let gt = read_ground_truth(&gt_path)?;
    let specs = dataset
        .episodes
        .iter()
        .map(episode_spec)
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(s) = specs.iter().find(|s| !gt.contains_key(&s.episode_id)) {
        return Err(EvalError::GroundTruthEntryMissing {
            episode_id: s.episode_id,
            path: gt_path,
        });
    }
    Ok((dataset, specs, gt, gt_path))
}

/// Each scene the episodes need (`scene_id`s relative to `scenes_dir`), loaded once (in
/// parallel) and shared, keyed by `scene_id`.
///
/// # Errors
/// [`EvalError::Scene`] naming the scene and the first episode that needs it.
pub fn load_worlds(
    pending: &[&EpisodeSpec],
    scenes_dir: &Path,
    env: &EnvConfig,
) -> Result<BTreeMap<String, Arc<World>>, EvalError> {
    let mut first_use: BTreeMap<&str, u64> = BTreeMap::new();
    for spec in pending {
        first_use.entry(&spec.scene_id).or_insert(spec.episode_id);
    }
    let scenes: Vec<(&str, u64)> = first_use.into_iter().collect();
    scenes
        .par_iter()
        .map(|&(scene_id, episode_id)| {
            let world = load_world(scene_id, episode_id, scenes_dir, env)?;
            Ok((scene_id.to_owned(), Arc::new(world)))
        })
        .collect()
}

pub(crate) fn load_world(
    scene_id: &str,
    episode_id: u64,
    scenes_dir: &Path,
    env: &EnvConfig,
) -> Result<World, EvalError> {
    let fail = |problem: String| EvalError::Scene {
        scene_id: scene_id.to_owned(),
        episode_id,
        problem,
    };
    let path = resolve_scene_existing(scenes_dir, scene_id).map_err(|e| match e {
        DataError::Scene { problem, .. } => fail(problem),
        other => fail(other.to_string()),
    })?;
    build_world(&path, env).map_err(fail)
}

/// The world of the dataset scene file at `path` (read in habitat-sim's frame for its name),
/// or why it cannot be used.
pub(crate) fn build_world(path: &Path, env: &EnvConfig) -> Result<World, String> {
    let scene = Scene::load_dataset(path).map_err(|e| e.to_string())?;
    World::build(scene, env).map_err(|e| format!("no navigable space: {e}"))
}

fn run_episode(
    spec: &EpisodeSpec,
    world: &Arc<World>,
    gt: &GroundTruth,
    opts: &EvalOptions,
) -> Result<Finished, EvalError> {
    let episode_id = spec.episode_id;
    let mut env = Env::new(Arc::clone(world), opts.env.clone());
    let agent = opts
        .agent
        .build(opts.seed)
        .map_err(|problem| EvalError::Agent {
            name: opts.agent.name(),
            problem,
        })?;
    let mut agent: Box<dyn sasra_env::Policy + Send> = if opts.render_all {
        Box::new(sasra_env::WithSensors(agent, SensorSet::ALL))
    } else {
        agent
    };
    let record = rollout(&mut env, agent.as_mut(), spec)
        .map_err(|source| EvalError::Env { episode_id, source })?;
    score(&record, gt, opts)
}

/// An episode's metrics and predictions from its record.
/// VLN-CE's metrics of an episode as the environment recorded it, against its ground truth
/// (SPL's `d0` is the distance to the goal at reset, as habitat's is).
///
/// # Errors
/// A record or ground truth the metrics cannot be computed from (see `sasra_metrics`).
pub fn record_metrics(
    record: &EpisodeRecord,
    gt: &GroundTruth,
    cfg: &MetricsConfig,
) -> Result<EpisodeMetrics, MetricsError> {
    let trace = EpisodeTrace {
        positions: record
            .poses
            .iter()
            .map(|p| p.position.as_dvec3().to_array())
            .collect(),
        distance_to_goal_m: record
            .distance_to_goal_m
            .iter()
            .map(|&d| d.into())
            .collect(),
        stopped: record.stopped,
    };
    let d0 = trace
        .distance_to_goal_m
        .first()
        .copied()
        .unwrap_or(f64::INFINITY);
    episode_metrics(&trace, &gt.locations, d0, cfg)
}

pub(crate) fn score(
    record: &EpisodeRecord,
    gt: &GroundTruth,
    opts: &EvalOptions,
) -> Result<Finished, EvalError> {
    let episode_id = record.episode_id;
    let metrics = record_metrics(record, gt, &opts.metrics)
        .map_err(|source| EvalError::Metrics { episode_id, source })?;
    Ok(Finished {
        episode: EpisodeLine::new(episode_id, &metrics, record),
        predictions: predictions(record),
    })
}

/// Aggregates in episode-id order and writes the final files.
pub(crate) fn finish(
    opts: &EvalOptions,
    done: BTreeMap<u64, Finished>,
) -> Result<Aggregate, EvalError> {
    finish_into(&opts.split_file, &opts.out_dir, done)
}

/// [`finish`] into `out_dir`, for the episodes of `split_file` in `done`.
pub(crate) fn finish_into(
    split_file: &Path,
    out_dir: &Path,
    done: BTreeMap<u64, Finished>,
) -> Result<Aggregate, EvalError> {
    let ordered: Vec<_> = done
        .into_values()
        .map(|f| (f.episode, f.predictions))
        .collect();
    let metrics: Vec<_> = ordered.iter().map(|(line, _)| line.metrics).collect();
    let stats = aggregate(&metrics).map_err(|_| EvalError::NoEpisodes {
        path: split_file.to_path_buf(),
    })?;
    write_finals(out_dir, &stats, &ordered)?;
    Ok(stats)
}

/// The episode ids of the split `fp` was run on, after checking the file is the one it read.
pub(crate) fn read_split_ids(fp: &Fingerprint) -> Result<BTreeSet<u64>, EvalError> {
    let digest = resume::file_digest(&fp.split_file)?;
    if !fp.split_fnv1a.is_empty() && digest != fp.split_fnv1a {
        return Err(EvalError::Merge {
            part: fp.split_file.clone(),
            problem: format!(
                "the split changed since the parts ran (content {digest}, the parts read {})",
                fp.split_fnv1a
            ),
        });
    }
    Ok(read_dataset(&fp.split_file)?
        .episodes
        .iter()
        .map(|e| e.episode_id)
        .collect())
}
