//! A run directory and its stages. The state file is the one source of truth: every unit of
//! work (a collection round, an epoch's training, a validation) writes its results first and
//! then commits by rewriting `state.json` atomically, so a process killed at any moment leaves
//! the state of the last finished unit, and a re-run does the next unit again from there.
//! Each unit is deterministic given its inputs (a seeded data order, a seeded DAgger mix,
//! checkpoints loaded from disk at the start of each unit whether or not the process was
//! interrupted), so an interrupted run ends with the same bytes as an uninterrupted one.
//!
//! This file holds the run's types, the stage loop ([`run`]) and the commit point; the stages
//! live beside it: `identity` (what a run's trajectories depend on, opening and resuming a run
//! directory, taking another run's store or starting checkpoint), `collect` (the expert's round
//! and DAgger's), `epoch` (training epochs, mid-epoch and epoch checkpoints), `validate`
//! (validation, early stopping's bookkeeping, the teacher-forced diagnostics) and `subset` (the
//! seeded training and validation episodes).
//!
//! ```text
//! <run>/run.json                 the resolved configuration (checked on every re-run)
//! <run>/state.json               where the run is (the commit point)
//! <run>/results.json             per-epoch loss and validation, the best epoch, the store's size
//! <run>/log.jsonl                every iteration, collection and validation, with timings
//! <run>/events/                  TensorBoard event files (loss, LR, validation, throughput)
//! <run>/store.redb               the feature store
//! <run>/val_store.redb           the expert's trajectories of the validation episodes, read
//!                                by the teacher-forced diagnostics (p(STOP), accuracy)
//! <run>/backbones.safetensors    the frozen backbones
//! <run>/val_seen/                the validation subset's episodes (when --val-episodes is set)
//! <run>/checkpoints/epoch_NNN/   checkpoint.safetensors, config.json, backbones.safetensors,
//!                                optimizer.bpk (Adam), trainer.json (epoch, round, iteration)
//! <run>/best, <run>/last         links to the best (val_seen SPL, then SR) and the latest epoch
//! <run>/val/epoch_NNN/           each validation's stats.json, episodes.jsonl, predictions.json
//! ```

use rayon::prelude::*;
use sasra_agent::{collect_episode, env_config_for, map_config_for, LearnedAgent};
use sasra_data::{read_dataset, read_ground_truth, write_dataset, write_ground_truth};
use sasra_env::{EnvConfig, EpisodeSpec, World};
use sasra_eval::{episode_spec, evaluate_batched, load_worlds, EvalOptions};
use sasra_map::MapConfig;
use sasra_metrics::{Aggregate, MetricsConfig};
use sasra_model::diagnostics::{teacher_forced, Diagnostics};
use sasra_model::{
    backend, file_digest, load_checkpoint, load_checkpoint_on, load_word_embeddings,
    save_checkpoint, Backbones, Model, ModelConfig, Trainer, TrainerConfig,
};
use sasra_scene::Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::config::{check_same, BenchIdentity, ProtocolConfig, Regime, RunConfig};
use crate::early_stop::after_validation;
use crate::error::io;
use crate::record::Trajectory;
use crate::store::{FeatureStore, TrajKey};
use crate::ProtocolError;

mod collect;
mod epoch;
mod identity;
mod subset;
mod validate;

pub use identity::observation_identity;
pub use subset::write_split_subset;

use collect::Walk;
use epoch::{checkpoint_name, link};
use subset::{pick_train, seeded_subset, write_val_subset};

/// The resolved configuration.
pub const RUN_FILE: &str = "run.json";
/// The commit point.
pub const STATE_FILE: &str = "state.json";
/// Per-epoch results and the best epoch.
pub const RESULTS_FILE: &str = "results.json";
/// The JSON-lines log.
pub const LOG_FILE: &str = "log.jsonl";
/// The feature store.
pub const STORE_FILE: &str = "store.redb";
/// The expert's trajectories of the validation episodes, for the diagnostics.
pub const VAL_STORE_FILE: &str = "val_store.redb";
/// Training trajectories the diagnostics read each epoch (a fixed seeded sample).
const DIAGNOSTIC_EPISODES: usize = 100;
/// Epoch checkpoints.
pub const CHECKPOINTS_DIR: &str = "checkpoints";
const BACKBONES: &str = "backbones.safetensors";
const OPTIMIZER: &str = "optimizer.bpk";
const TRAINER: &str = "trainer.json";
/// Trajectories collected in parallel and committed together.
const COMMIT_EVERY: usize = 16;

/// What to train, on what, and where.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// A benchmark directory: `train/`, `val_seen/` and `scenes/` (as `sasra data gen` writes).
    pub bench_dir: PathBuf,
    pub out_dir: PathBuf,
    pub model: ModelConfig,
    pub map: MapConfig,
    /// The task contract; its cameras are replaced by the model's.
    pub env: EnvConfig,
    pub protocol: ProtocolConfig,
    /// Seeds the weights, the backbones, the subsets, the data order and the DAgger mix.
    pub seed: u64,
    /// VLN-CE's GloVe table, loaded and frozen.
    pub word_embeddings: Option<PathBuf>,
    /// The checkpoint the `dagger` regime starts from.
    pub start_checkpoint: Option<PathBuf>,
    /// Frozen encoders to use instead of random ones drawn from the seed (`sasra pretrain`'s
    /// `backbones.safetensors`), copied into the run. Without it, a `dagger` run takes the
    /// ones beside its starting checkpoint.
    pub backbones: Option<PathBuf>,
    /// Parts each training step's batch is cut into, one thread each (results are the same
    /// bytes for a given count on any machine). `None`: the count a resumed run recorded, else
    /// one per core.
    pub shards: Option<usize>,
    /// Another run's store (its `store.redb`, or the run directory) to take the teacher-forcing
    /// trajectories from instead of collecting them, when both runs see the same observations
    /// (see [`observation_identity`]): Seq2Seq and CMA, say, share one. Not part of the run's
    /// identity: the trajectories are the same bytes either way.
    pub store_from: Option<PathBuf>,
    /// Within an epoch, a checkpoint of the weights, Adam's state and the epoch's place is
    /// committed once this much time has passed since the last one (`Duration::ZERO`: after
    /// every iteration), so a killed run resumes mid-epoch; `None`: only at epoch ends. Not
    /// part of the run's identity: the bytes are the same either way.
    pub save_every: Option<std::time::Duration>,
}

/// The stage a progress report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Collecting a round's trajectories (0 = teacher forcing), in episodes.
    Collect { round: u32 },
    /// Training an epoch (global index) in a round, in iterations.
    Train { epoch: usize, round: u32 },
    /// Validating an epoch on val_seen, in episodes.
    Validate { epoch: usize },
    /// The expert walking the validation episodes once, for the diagnostics, in episodes.
    CollectVal,
}

/// Where a run is.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub stage: Stage,
    pub done: usize,
    pub total: usize,
    /// The last iteration's loss (training only).
    pub loss: Option<f32>,
}

/// One validated epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochResult {
    pub epoch: usize,
    /// 0 = teacher forcing, n = DAgger round n.
    pub round: u32,
    pub iterations: usize,
    pub mean_loss: f64,
    /// The LR at the epoch's last iteration.
    pub last_lr: f64,
    /// val_seen metrics (VLN-CE's stats) of the epoch's weights; `None` until validated.
    pub val: Option<Aggregate>,
    /// What teacher forcing taught the epoch's weights, measured on expert trajectories
    /// (written with the validation; absent in runs from before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diagnostics: Option<EpochDiagnostics>,
}

/// The teacher-forced diagnostics of an epoch's weights ([`sasra_model::diagnostics`]): on a
/// fixed seeded sample of the store's training trajectories, and on the expert's trajectories
/// of the validation episodes (`val_store.redb`, collected once).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochDiagnostics {
    pub train: Diagnostics,
    pub val_seen: Diagnostics,
}

/// The commit point of a run (`state.json`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunState {
    /// The round being worked on: 0 = teacher forcing, n = DAgger round n.
    pub round: u32,
    /// Rounds whose collection is complete (rounds `0..collected` are in the store).
    pub collected: u32,
    /// Epochs of the current round trained so far.
    pub epochs_in_round: usize,
    /// Every trained epoch, validated or not (the last may await validation).
    pub epochs: Vec<EpochResult>,
    /// The checkpoint of the latest trained epoch (or the starting one), relative to the run.
    pub last: Option<String>,
    /// The best validated epoch so far (val_seen SPL, then SR).
    pub best: Option<usize>,
    /// Teacher-forcing epochs validated since the best one.
    pub since_best: usize,
    /// Whether teacher forcing stopped early (before `max_epochs`).
    pub stopped_early: bool,
    pub finished: bool,
    /// The epoch in progress, where a mid-epoch checkpoint left it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial: Option<PartialEpoch>,
}

/// An epoch part-trained: its first `batches` batches are in `checkpoint`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartialEpoch {
    pub epoch: usize,
    /// Batches trained (the index of the next one in the epoch's seeded order).
    pub batches: usize,
    /// The checkpoint after them, relative to the run.
    pub checkpoint: String,
    /// The losses of those batches, summed (the epoch's mean loss needs them).
    pub loss_sum: f64,
    /// Episode-steps of those batches.
    pub steps: usize,
    /// Training seconds spent on them, over every process that worked on the epoch.
    pub seconds: f64,
    /// Processes that worked on the epoch so far.
    pub segments: usize,
}

/// What a finished run did.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    pub epochs: usize,
    pub best_epoch: Option<usize>,
    pub best: Option<Aggregate>,
    pub stopped_early: bool,
    pub store: crate::StoreStats,
    pub out_dir: PathBuf,
}

/// Runs (or resumes) the protocol in `opts.out_dir`.
///
/// # Errors
/// Bad options, a benchmark without a split, a run directory of another configuration, a
/// damaged store or checkpoint, a failed write. Whatever was committed before the error stays,
/// and the next run continues from it.
pub fn run(
    opts: &RunOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<RunReport, ProtocolError> {
    let mut r = Run::open(opts)?;
    if let Some(src) = &opts.store_from {
        r.import_store(src, progress)?;
    }
    loop {
        let mut state = r.state.clone();
        if state.finished {
            break;
        }
        if state.collected <= state.round {
            r.collect_round(state.round, progress)?;
            state.collected = state.round + 1;
            r.commit(state)?;
            continue;
        }
        if state.epochs.last().is_some_and(|e| e.val.is_none()) {
            r.validate_last(progress)?;
            continue;
        }
        if r.round_over() {
            let rounds = r.cfg.protocol.rounds() as u32;
            if state.round < rounds {
                if state.round == 0 {
                    // DAgger starts from teacher forcing's best.
                    state.last = state.best.map(checkpoint_name).or(state.last);
                }
                state.round += 1;
                state.epochs_in_round = 0;
                r.log(serde_json::json!({"event": "round", "round": state.round,
                    "beta": r.beta(state.round)}))?;
            } else {
                state.finished = true;
            }
            r.commit(state)?;
            continue;
        }
        r.train_epoch(progress)?;
    }
    r.report()
}

struct Run {
    opts: RunOptions,
    cfg: RunConfig,
    dir: PathBuf,
    state: RunState,
    store: FeatureStore,
    /// What the store was made with (checked on every open).
    store_identity: serde_json::Value,
    backbones: Backbones,
    env: EnvConfig,
    map: MapConfig,
    train_specs: Vec<EpisodeSpec>,
    val_split: PathBuf,
    scenes_dir: PathBuf,
    log: Mutex<std::fs::File>,
    /// TensorBoard scalars (a new event file per process; TensorBoard reads them all).
    events: Mutex<sasra_events::EventWriter>,
}

impl Run {
    /// Writes `state` as the commit point, points `best` and `last` at their checkpoints, writes
    /// the results, and removes checkpoints nothing points to.
    fn commit(&mut self, state: RunState) -> Result<(), ProtocolError> {
        write_atomic(&self.dir.join(STATE_FILE), &pretty(&to_json(&state)))?;
        self.state = state;
        if let Some(last) = &self.state.last {
            link(&self.dir, "last", last)?;
        }
        if let Some(best) = self.state.best {
            link(&self.dir, "best", &checkpoint_name(best))?;
        }
        let results = serde_json::json!({
            "epochs": self.state.epochs,
            "best_epoch": self.state.best,
            "best": self.state.best.and_then(|b| self.state.epochs.get(b)),
            "stopped_early": self.state.stopped_early,
            "finished": self.state.finished,
        });
        write_atomic(&self.dir.join(RESULTS_FILE), &pretty(&results))?;
        self.clean_partial()
    }

    /// Removes half-written checkpoints and those neither `last` nor `best` names.
    fn clean_partial(&self) -> Result<(), ProtocolError> {
        let dir = self.dir.join(CHECKPOINTS_DIR);
        let keep: Vec<String> = [
            self.state.last.clone(),
            self.state.best.map(checkpoint_name),
            self.state.partial.as_ref().map(|p| p.checkpoint.clone()),
        ]
        .into_iter()
        .flatten()
        .collect();
        for entry in std::fs::read_dir(&dir).map_err(io(&dir))? {
            let entry = entry.map_err(io(&dir))?;
            let name = format!("{CHECKPOINTS_DIR}/{}", entry.file_name().to_string_lossy());
            if !keep.contains(&name) {
                let path = entry.path();
                std::fs::remove_dir_all(&path).map_err(io(&path))?;
            }
        }
        Ok(())
    }

    fn log(&self, mut line: serde_json::Value) -> Result<(), ProtocolError> {
        if let Some(obj) = line.as_object_mut() {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64());
            obj.insert("time".into(), t.into());
        }
        let path = self.dir.join(LOG_FILE);
        let mut f = self.log.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(format!("{line}\n").as_bytes())
            .map_err(io(&path))
    }

    /// TensorBoard scalars at `step`.
    fn scalars(&self, step: usize, values: &[(&str, f64)]) -> Result<(), ProtocolError> {
        let mut w = self.events.lock().unwrap_or_else(|e| e.into_inner());
        for (tag, v) in values {
            w.add_scalar_now(tag, step as i64, *v as f32)?;
        }
        Ok(())
    }

    fn report(&self) -> Result<RunReport, ProtocolError> {
        Ok(RunReport {
            epochs: self.state.epochs.len(),
            best_epoch: self.state.best,
            best: self
                .state
                .best
                .and_then(|b| self.state.epochs_val(b))
                .cloned(),
            stopped_early: self.state.stopped_early,
            store: self.store.stats()?,
            out_dir: self.dir.clone(),
        })
    }
}

impl RunState {
    fn epochs_val(&self, epoch: usize) -> Option<&Aggregate> {
        self.epochs.get(epoch).and_then(|e| e.val.as_ref())
    }
}

fn to_json(value: &impl Serialize) -> serde_json::Value {
    serde_json::to_value(value).unwrap_or(serde_json::Value::Null)
}

fn pretty(value: &serde_json::Value) -> Vec<u8> {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.push('\n');
    text.into_bytes()
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ProtocolError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    serde_json::from_str(&text).map_err(|e| ProtocolError::RunFile {
        path: path.to_path_buf(),
        problem: e.to_string(),
    })
}

/// Writes through a temporary file beside `path`, synced, then renamed.
/// The JSON-lines log for appending, without the torn last line that a process killed (or a
/// disk filled) mid-write left, so every line of it stays readable.
fn open_log(path: &Path) -> Result<std::fs::File, ProtocolError> {
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .read(true)
        .append(true)
        .open(path)
        .map_err(io(path))?;
    let mut text = Vec::new();
    f.read_to_end(&mut text).map_err(io(path))?;
    let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if whole < text.len() {
        f.set_len(whole as u64).map_err(io(path))?;
    }
    Ok(f)
}

/// [`sasra_scene::write_atomic`], its error as ours (the file and the system's reason).
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ProtocolError> {
    sasra_scene::write_atomic(path, bytes).map_err(|e| match e {
        sasra_scene::SceneError::Io { path, source } => ProtocolError::Io { path, source },
        other => ProtocolError::Io {
            path: path.to_owned(),
            source: std::io::Error::other(other.to_string()),
        },
    })
}
