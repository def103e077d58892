//! A split driven from outside the evaluator, one action at a time (the Python package's
//! `Env` and `VectorEnv`): the episodes in file order with their ground truth, scenes loaded
//! the first time an episode needs them, and each episode recorded and scored exactly as
//! [`crate::evaluate`] records and scores it, so a caller that takes the same actions gets the
//! same `episodes.jsonl` lines.

use sasra_data::{GroundTruth, GroundTruthMap};
use sasra_env::World;
use sasra_env::{Action, Env, EnvConfig, EpisodeRecord, EpisodeSpec, Observations, SensorSet};
use sasra_metrics::{EpisodeMetrics, MetricsConfig};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::evaluate::{load_world, read_split};
use crate::output::{predictions, EpisodeLine, PredictionStep};
use crate::{record_metrics, EvalError};

/// One episode of an [`OpenSplit`] as a caller sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitEpisode {
    pub spec: EpisodeSpec,
    /// `info.geodesic_distance` of the file, when it has one (VLN-CE's progress sensor divides
    /// by it).
    pub file_geodesic_m: Option<f64>,
    /// `trajectory_id` of the file.
    pub trajectory_id: u64,
    /// `reference_path` of the file.
    pub reference_path: Vec<[f64; 3]>,
}

/// A split opened for stepping: its episodes, their ground truth and the scenes they need.
/// Share it (`Arc`) between the environments that step it; scenes load once each.
#[derive(Debug)]
pub struct OpenSplit {
    split_file: PathBuf,
    gt_file: PathBuf,
    scenes_dir: PathBuf,
    env: EnvConfig,
    metrics: MetricsConfig,
    episodes: Vec<SplitEpisode>,
    gt: GroundTruthMap,
    /// One slot per scene asked for, filled by the first load that succeeds.
    worlds: Mutex<BTreeMap<String, Arc<WorldSlot>>>,
}

/// A scene's world once loaded; locked while it loads.
type WorldSlot = Mutex<Option<Arc<World>>>;

/// `m` locked; a panic while it was held cannot leave these maps or slots half-written (each
/// is one insert or one assignment).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl OpenSplit {
    /// Reads `split_file` and its ground truth (`gt_file`, or `{split}_gt.json.gz` beside it)
    /// as [`crate::evaluate`] does; no scene is loaded yet.
    ///
    /// # Errors
    /// The [`EvalError`] `evaluate` gives for the same files: a file that cannot be read or
    /// parsed, a split without episodes, an episode without goal or ground truth.
    pub fn open(
        split_file: &Path,
        gt_file: Option<&Path>,
        scenes_dir: &Path,
        env: EnvConfig,
        metrics: MetricsConfig,
    ) -> Result<OpenSplit, EvalError> {
        let (raw, specs, gt, gt_file) = read_split(split_file, gt_file)?;
        let episodes = specs
            .into_iter()
            .zip(raw.episodes)
            .map(|(spec, ep)| SplitEpisode {
                spec,
                file_geodesic_m: ep.info.map(|i| i.geodesic_distance),
                trajectory_id: ep.trajectory_id,
                reference_path: ep.reference_path.unwrap_or_default(),
            })
            .collect();
        Ok(OpenSplit {
            split_file: split_file.to_path_buf(),
            gt_file,
            scenes_dir: scenes_dir.to_path_buf(),
            env,
            metrics,
            episodes,
            gt,
            worlds: Mutex::new(BTreeMap::new()),
        })
    }

    /// The split's episodes, in file order.
    pub fn episodes(&self) -> &[SplitEpisode] {
        &self.episodes
    }

    pub fn split_file(&self) -> &Path {
        &self.split_file
    }

    pub fn env_config(&self) -> &EnvConfig {
        &self.env
    }

    pub fn metrics_config(&self) -> &MetricsConfig {
        &self.metrics
    }

    /// The world of `episode`'s scene, loaded on first use and kept. Environments that ask
    /// for a scene being loaded wait for that load rather than repeat it.
    ///
    /// # Errors
    /// [`EvalError::Scene`] naming the scene and the episode, as `evaluate` gives it; a failed
    /// load is tried again on the next call.
    pub fn world(&self, episode: &EpisodeSpec) -> Result<Arc<World>, EvalError> {
        let entry = {
            let mut worlds = lock(&self.worlds);
            Arc::clone(worlds.entry(episode.scene_id.clone()).or_default())
        };
        let mut world = lock(&entry);
        if let Some(w) = world.as_ref() {
            return Ok(Arc::clone(w));
        }
        let loaded = Arc::new(load_world(
            &episode.scene_id,
            episode.episode_id,
            &self.scenes_dir,
            &self.env,
        )?);
        *world = Some(Arc::clone(&loaded));
        Ok(loaded)
    }

    fn ground_truth(&self, episode_id: u64) -> Result<&GroundTruth, EvalError> {
        self.gt
            .get(&episode_id)
            .ok_or_else(|| EvalError::GroundTruthEntryMissing {
                episode_id,
                path: self.gt_file.clone(),
            })
    }
}

/// One episode of an [`OpenSplit`] being stepped, recorded as the evaluator records it.
#[derive(Debug)]
pub struct Stepper {
    split: Arc<OpenSplit>,
    index: usize,
    env: Env,
    record: EpisodeRecord,
    obs: Observations,
    done: bool,
}

impl Stepper {
    /// Resets episode `index` (file order) of `split`, rendering `sensors`.
    ///
    /// # Errors
    /// [`EvalError::NoEpisodes`] for an index past the end; a scene that cannot be loaded; a
    /// start the environment refuses.
    pub fn start(
        split: &Arc<OpenSplit>,
        index: usize,
        sensors: SensorSet,
    ) -> Result<Stepper, EvalError> {
        let episode = split
            .episodes
            .get(index)
            .ok_or_else(|| EvalError::NoEpisodes {
                path: split.split_file.clone(),
            })?;
        let world = split.world(&episode.spec)?;
        let mut env = Env::new(world, split.env.clone());
        env.set_sensors(sensors);
        let episode_id = episode.spec.episode_id;
        let obs = env
            .reset(&episode.spec)
            .map_err(|source| EvalError::Env { episode_id, source })?;
        Ok(Stepper {
            split: Arc::clone(split),
            index,
            record: EpisodeRecord::begin(&env, &obs),
            env,
            obs,
            done: false,
        })
    }

    /// Takes `action`; the observations are then [`Stepper::observations`].
    ///
    /// # Errors
    /// [`EvalError::Env`] when the episode is already over.
    pub fn step(&mut self, action: Action) -> Result<StepOutcome, EvalError> {
        let episode_id = self.episode().spec.episode_id;
        let (done, collided) = self
            .record
            .step(&mut self.env, &mut self.obs, action)
            .map_err(|source| EvalError::Env { episode_id, source })?;
        self.done = done;
        Ok(StepOutcome { collided })
    }

    /// What the agent observes now.
    pub fn observations(&self) -> &Observations {
        &self.obs
    }

    /// What the agent observes now, the image buffers moved out rather than copied: until the
    /// next step, [`Stepper::observations`] has empty images (its pose, expert action and
    /// tokens stay).
    pub fn take_observations(&mut self) -> Observations {
        let obs = &mut self.obs;
        Observations {
            rgb: std::mem::take(&mut obs.rgb),
            depth: std::mem::take(&mut obs.depth),
            semantic: std::mem::take(&mut obs.semantic),
            instance: std::mem::take(&mut obs.instance),
            ..obs.clone()
        }
    }

    /// The episode is over (STOP, or the action cap).
    pub fn done(&self) -> bool {
        self.done
    }

    /// Index of the episode in the split's file order.
    pub fn index(&self) -> usize {
        self.index
    }

    pub fn episode(&self) -> &SplitEpisode {
        &self.split.episodes[self.index]
    }

    pub fn record(&self) -> &EpisodeRecord {
        &self.record
    }

    /// The geodesic distance to the goal now (metres; infinite off the navigable space).
    pub fn distance_to_goal_m(&self) -> f32 {
        self.env.distance_to_goal_m().unwrap_or(f32::INFINITY)
    }

    /// VLN-CE's `progress`: `(d_file - d) / d_file` with `d_file` the file's
    /// `info.geodesic_distance` (the start's distance when the file has none), and 0 where the
    /// goal is unreachable.
    pub fn progress(&self) -> f64 {
        let d = f64::from(self.distance_to_goal_m());
        if !d.is_finite() {
            return 0.0;
        }
        let d0 = self
            .episode()
            .file_geodesic_m
            .unwrap_or_else(|| f64::from(self.record.distance_to_goal_m[0]));
        if d0 > 0.0 {
            (d0 - d) / d0
        } else {
            0.0
        }
    }

    /// VLN-CE's metrics of the episode so far, as if it ended here (success needs STOP).
    ///
    /// # Errors
    /// [`EvalError::Metrics`] when they cannot be computed (a ground-truth path without points).
    pub fn metrics(&self) -> Result<EpisodeMetrics, EvalError> {
        let episode_id = self.episode().spec.episode_id;
        let gt = self.split.ground_truth(episode_id)?;
        record_metrics(&self.record, gt, &self.split.metrics)
            .map_err(|source| EvalError::Metrics { episode_id, source })
    }

    /// The episode's line of `episodes.jsonl`, as `evaluate` writes it.
    ///
    /// # Errors
    /// As [`Stepper::metrics`].
    pub fn line(&self) -> Result<EpisodeLine, EvalError> {
        Ok(EpisodeLine::new(
            self.episode().spec.episode_id,
            &self.metrics()?,
            &self.record,
        ))
    }

    /// The episode's leaderboard predictions so far.
    pub fn predictions(&self) -> Vec<PredictionStep> {
        predictions(&self.record)
    }
}

/// What one [`Stepper::step`] did besides moving.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// The forward step was blocked (the agent slid or stayed).
    pub collided: bool,
}
