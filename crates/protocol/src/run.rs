//! A run directory and its stages. The state file is the one source of truth: every unit of
//! work (a collection round, an epoch's training, a validation) writes its results first and
//! then commits by rewriting `state.json` atomically, so a process killed at any moment leaves
//! the state of the last finished unit, and a re-run does the next unit again from there.
//! Each unit is deterministic given its inputs (a seeded data order, a seeded DAgger mix,
//! checkpoints loaded from disk at the start of each unit whether or not the process was
//! interrupted), so an interrupted run ends with the same bytes as an uninterrupted one.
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

/// What a teacher-forcing trajectory depends on besides the benchmark, the episodes, the seed
/// and the frozen encoders: the cameras and limits the expert walks under, the map the agent
/// keeps (none for models without one), the step cap, and the encoders' kind and widths. Two
/// runs with the same identity record the same bytes, whatever their models' other fields.
///
/// # Errors
/// A map config that does not fit the model.
pub fn observation_identity(
    model: &ModelConfig,
    map: &MapConfig,
    env: &EnvConfig,
) -> Result<serde_json::Value, ProtocolError> {
    let map = if model.uses_map() {
        Some(map_config_for(model, map)?)
    } else {
        None
    };
    Ok(serde_json::json!({
        "env": env_config_for(model, env),
        "map": map,
        "max_steps": model.max_steps,
        "backbone": model.backbone,
        "rgb_channels": model.rgb_channels,
        "depth_channels": model.depth_channels,
    }))
}

/// A store's identity with its model, map and environment replaced by what its teacher-forcing
/// trajectories depend on ([`observation_identity`]), and without the DAgger settings or the
/// training subset's size (an episode's trajectory does not depend on which others are drawn).
fn store_view(
    identity: &serde_json::Value,
    path: &Path,
) -> Result<serde_json::Value, ProtocolError> {
    fn field<T: for<'de> Deserialize<'de>>(
        v: &serde_json::Value,
        name: &str,
        path: &Path,
    ) -> Result<T, ProtocolError> {
        serde_json::from_value(v.get(name).cloned().unwrap_or_default()).map_err(|e| {
            ProtocolError::Store {
                path: path.to_path_buf(),
                problem: format!("identity field `{name}`: {e}"),
            }
        })
    }
    let model: ModelConfig = field(identity, "model", path)?;
    let map: MapConfig = field(identity, "map", path)?;
    let env: EnvConfig = field(identity, "env", path)?;
    let mut view = identity.clone();
    if let Some(obj) = view.as_object_mut() {
        // Round 0 is the expert's alone: it depends on no starting checkpoint.
        for k in [
            "model",
            "map",
            "env",
            "train_episodes",
            "dagger_episodes",
            "dagger_beta",
            "start_checkpoint",
        ] {
            obj.remove(k);
        }
        obj.insert(
            "observations".into(),
            observation_identity(&model, &map, &env)?,
        );
    }
    Ok(view)
}

/// How a collection walks its episodes: the expert alone (`policy` none, beta 1) or DAgger's
/// mix, and what its progress reports say.
struct Walk<'a> {
    worlds: &'a BTreeMap<String, Arc<World>>,
    policy: Option<&'a Model>,
    round: u32,
    beta: f64,
    stage: Stage,
    /// The episodes of the whole collection, those already stored included.
    total: usize,
}

fn checkpoint_name(epoch: usize) -> String {
    format!("{CHECKPOINTS_DIR}/epoch_{epoch:03}")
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
    fn open(opts: &RunOptions) -> Result<Run, ProtocolError> {
        opts.protocol.validate()?;
        opts.model.validate()?;
        if opts.protocol.regime == Regime::Dagger && opts.start_checkpoint.is_none() {
            return Err(ProtocolError::Options {
                field: "from",
                problem: "the dagger regime starts from a checkpoint (--from)".into(),
            });
        }
        if opts.protocol.regime != Regime::Dagger && opts.start_checkpoint.is_some() {
            return Err(ProtocolError::Options {
                field: "from",
                problem: "a starting checkpoint needs --regime dagger".into(),
            });
        }
        let bench = &opts.bench_dir;
        let split = |name: &str| bench.join(name).join(format!("{name}.json.gz"));
        let (train_file, val_file) = (split("train"), split("val_seen"));
        let scenes_dir = bench.join("scenes");
        for (file, what) in [(&train_file, "train"), (&val_file, "val_seen")] {
            for f in [file.clone(), sasra_data::ground_truth_path(file)] {
                if !f.is_file() {
                    return Err(ProtocolError::Benchmark {
                        path: bench.clone(),
                        problem: format!(
                            "no {} (a benchmark directory holds train/, val_seen/ and scenes/; the {what} split is missing)",
                            f.display()
                        ),
                    });
                }
            }
        }
        if !scenes_dir.is_dir() {
            return Err(ProtocolError::Benchmark {
                path: bench.clone(),
                problem: format!("no scenes directory {}", scenes_dir.display()),
            });
        }
        let hash = |p: &Path| -> Result<String, ProtocolError> { Ok(file_digest(p)?) };
        let benchmark = BenchIdentity {
            train: hash(&train_file)?,
            train_gt: hash(&sasra_data::ground_truth_path(&train_file))?,
            val_seen: hash(&val_file)?,
            val_seen_gt: hash(&sasra_data::ground_truth_path(&val_file))?,
        };
        let dir = opts.out_dir.clone();
        std::fs::create_dir_all(dir.join(CHECKPOINTS_DIR)).map_err(io(&dir))?;

        let mut model_cfg = opts.model.clone();
        model_cfg.freeze_word_embeddings |= opts.word_embeddings.is_some();
        let backbones_file = dir.join(BACKBONES);
        let source = opts.backbones.clone().or_else(|| {
            let beside = opts.start_checkpoint.as_ref()?.with_file_name(BACKBONES);
            beside.is_file().then_some(beside)
        });
        let backbones = if backbones_file.is_file() {
            if let Some(src) = &source {
                if hash(src)? != hash(&backbones_file)? {
                    return Err(ProtocolError::Options {
                        field: "backbones",
                        problem: format!(
                            "{} are not the encoders this run was made with ({}); use another --out",
                            src.display(),
                            backbones_file.display()
                        ),
                    });
                }
            }
            Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?.load(&backbones_file)?
        } else if let Some(src) = &source {
            // The encoders must fit the model before anything is written.
            let b = Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?.load(src)?;
            let bytes = std::fs::read(src).map_err(io(src))?;
            write_atomic(&backbones_file, &bytes)?;
            b
        } else {
            let b = Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?;
            b.save(&backbones_file)?;
            b
        };
        let run_file = dir.join(RUN_FILE);
        let stored = match run_file.is_file() {
            true => Some(read_json::<serde_json::Value>(&run_file)?),
            false => None,
        };
        let recorded_shards = stored
            .as_ref()
            .and_then(|v| v.get("shards")?.as_u64())
            .map(|n| n as usize);
        let cfg = RunConfig {
            model: model_cfg,
            map: opts.map.clone(),
            env: opts.env.clone(),
            protocol: opts.protocol.clone(),
            seed: opts.seed,
            benchmark,
            backbones: hash(&backbones_file)?,
            word_embeddings: opts.word_embeddings.as_deref().map(hash).transpose()?,
            start_checkpoint: opts.start_checkpoint.as_deref().map(hash).transpose()?,
            shards: opts
                .shards
                .or(recorded_shards)
                .unwrap_or_else(sasra_model::train::default_shards),
        };
        if cfg.shards == 0 {
            return Err(ProtocolError::Options {
                field: "shards",
                problem: "must be at least 1".into(),
            });
        }
        let cfg_json = to_json(&cfg);
        match &stored {
            Some(stored) => check_same(&run_file, "run", stored, &cfg_json)?,
            None => write_atomic(&run_file, &pretty(&cfg_json))?,
        }
        let store_identity = serde_json::json!({
            "model": cfg.model, "map": cfg.map, "env": cfg.env, "seed": cfg.seed,
            "benchmark": cfg.benchmark, "backbones": cfg.backbones,
            "train_episodes": cfg.protocol.train_episodes,
            "dagger_episodes": cfg.protocol.dagger_episodes,
            "dagger_beta": cfg.protocol.dagger_beta,
            "start_checkpoint": cfg.start_checkpoint,
        });
        let store = FeatureStore::open(&dir.join(STORE_FILE), &store_identity)?;

        let env = env_config_for(&cfg.model, &cfg.env);
        let map = map_config_for(&cfg.model, &cfg.map)?;
        let train_specs = pick_train(&train_file, cfg.protocol.train_episodes, cfg.seed)?;
        let val_split = match cfg.protocol.val_episodes {
            None => val_file,
            Some(n) => write_val_subset(&val_file, &dir, n, cfg.seed)?,
        };
        let state_file = dir.join(STATE_FILE);
        let state = if state_file.is_file() {
            read_json::<RunState>(&state_file)?
        } else {
            RunState::default()
        };
        let dir_for_events = dir.join("events");
        let log_path = dir.join(LOG_FILE);
        let log = open_log(&log_path)?;
        let mut r = Run {
            opts: opts.clone(),
            cfg,
            dir,
            state,
            store,
            store_identity,
            backbones,
            env,
            map,
            train_specs,
            val_split,
            scenes_dir,
            log: Mutex::new(log),
            events: Mutex::new(sasra_events::EventWriter::create(&dir_for_events)?),
        };
        if !state_file.is_file() {
            let mut state = RunState::default();
            if let Some(start) = &opts.start_checkpoint {
                state.last = Some(r.import_start(start)?);
                state.round = 1;
                state.collected = 1;
            }
            r.commit(state)?;
        } else {
            r.clean_partial()?;
        }
        r.check_store_complete()?;
        r.log(serde_json::json!({"event": "open", "state": r.state}))?;
        Ok(r)
    }

    /// Takes round 0 from another run's store (`--store-from`) when the two runs' trajectories
    /// would be the same bytes: the same benchmark, seed and frozen encoders, and the same
    /// [`observation_identity`], whatever the models behind them. This run's training episodes
    /// that the source holds are copied; the others (and any already here) are left to the
    /// collection.
    /// Nothing to do once round 0 is collected (a resumed run).
    ///
    /// A `dagger` run collects no round 0 of its own: with `--store-from` its round 0 is the
    /// source's teacher-forcing trajectories, every one of them (an error names how many the
    /// source lacks), and each DAgger epoch trains over them and the rounds so far, as the
    /// paper's aggregated dataset does. A killed import resumes (what was copied stays).
    fn import_store(
        &self,
        src: &Path,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let dagger = self.cfg.protocol.regime == Regime::Dagger;
        if self.state.collected > 0 && !dagger {
            return Ok(());
        }
        if dagger && !self.state.epochs.is_empty() && !self.store.keys()?.iter().any(|k| k.0 == 0) {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!(
                    "{} has trained without teacher-forcing trajectories; it cannot take them now (start it again in another --out)",
                    self.dir.display()
                ),
            });
        }
        let file = if src.is_dir() {
            src.join(STORE_FILE)
        } else {
            src.to_path_buf()
        };
        let same_file = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same_file(&file, self.store.path()) {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!("{} is this run's own store", file.display()),
            });
        }
        let (source, identity) = FeatureStore::open_existing(&file)?;
        let theirs = store_view(&identity, &file)?;
        let ours = store_view(&self.store_identity, self.store.path())?;
        if let Some((field, was, is)) =
            crate::config::first_difference(&theirs, &ours, String::new())
        {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!(
                    "{}: its trajectories were made with {field} = {was}; this run's are made with {field} = {is}, so they are not this run's",
                    file.display()
                ),
            });
        }
        let keys: Vec<(u32, u64)> = self
            .round_specs(0)
            .into_iter()
            .map(|s| (0, s.episode_id))
            .collect();
        let (total, started) = (keys.len(), Instant::now());
        let stage = Stage::Collect { round: 0 };
        let had = self.store.keys()?.len();
        let copied = self
            .store
            .copy_from(&source, &keys, COMMIT_EVERY * 4, |n| {
                progress(Progress {
                    stage,
                    done: had + n,
                    total,
                    loss: None,
                })
            })?;
        if dagger {
            let missing = self.missing_of_round(&self.store.keys()?.into_iter().collect(), 0);
            if missing > 0 {
                return Err(ProtocolError::Options {
                    field: "store_from",
                    problem: format!(
                        "{}: {missing} of this run's {total} training episodes have no teacher-forcing trajectory there (a dagger run trains over its source's whole round 0; give it the teacher-forcing run of the same --train-episodes and --seed)",
                        file.display()
                    ),
                });
            }
        }
        self.log(serde_json::json!({
            "event": "store_import", "from": file, "trajectories": copied,
            "seconds": started.elapsed().as_secs_f64(),
        }))
    }

    /// Copies the `dagger` regime's starting checkpoint into the run (weights, config,
    /// backbones from beside it), checking that it is this model.
    fn import_start(&self, weights: &Path) -> Result<String, ProtocolError> {
        let (model, cfg) = load_checkpoint(weights)?;
        if cfg != self.cfg.model {
            check_same(
                weights,
                "checkpoint",
                &to_json(&cfg),
                &to_json(&self.cfg.model),
            )?;
        }
        let name = format!("{CHECKPOINTS_DIR}/start");
        let info = serde_json::json!({"epoch": null, "round": 0, "iteration": 0});
        self.write_checkpoint(&name, &model, None, &info)?;
        Ok(name)
    }

    /// Writes the checkpoint directory `name` (relative to the run) whole or not at all: the
    /// weights and config, the run's frozen backbones (linked, not serialised again), Adam's
    /// state when training, and `info` as `trainer.json`, under a temporary name then renamed.
    fn write_checkpoint(
        &self,
        name: &str,
        model: &Model,
        trainer: Option<&Trainer>,
        info: &serde_json::Value,
    ) -> Result<(), ProtocolError> {
        let target = self.dir.join(name);
        let tmp = target.with_file_name(format!(
            ".{}.tmp",
            target
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default()
        ));
        let _ = std::fs::remove_dir_all(&tmp);
        save_checkpoint(&tmp, model, &self.cfg.model)?;
        if let Some(trainer) = trainer {
            trainer.save_optimizer(&tmp.join(OPTIMIZER))?;
        }
        let (from, to) = (self.dir.join(BACKBONES), tmp.join(BACKBONES));
        if std::fs::hard_link(&from, &to).is_err() {
            std::fs::copy(&from, &to).map_err(io(&to))?;
        }
        write_atomic(&tmp.join(TRAINER), &pretty(info))?;
        let _ = std::fs::remove_dir_all(&target);
        std::fs::rename(&tmp, &target).map_err(io(&target))
    }

    /// Every round the state calls collected is whole in the store (a store that lost
    /// trajectories, or another run's store, is an error, never trained on).
    fn check_store_complete(&self) -> Result<(), ProtocolError> {
        let keys: std::collections::BTreeSet<(u32, u64)> = self.store.keys()?.into_iter().collect();
        // A dagger run's round 0 is imported whole (`--store-from`) or absent; an import cut
        // short must be finished before anything trains on it.
        if self.cfg.protocol.regime == Regime::Dagger && keys.iter().any(|k| k.0 == 0) {
            let missing = self.missing_of_round(&keys, 0);
            if missing > 0 && self.opts.store_from.is_none() {
                return Err(ProtocolError::Store {
                    path: self.store.path().to_path_buf(),
                    problem: format!(
                        "the teacher-forcing trajectories were being imported ({missing} still missing): re-run with the same --store-from"
                    ),
                });
            }
        }
        let first = u32::from(self.opts.start_checkpoint.is_some());
        for round in first..self.state.collected {
            let missing = self.missing_of_round(&keys, round);
            if missing > 0 {
                return Err(ProtocolError::Store {
                    path: self.store.path().to_path_buf(),
                    problem: format!(
                        "round {round} was collected, but {missing} of its trajectories are not in the store"
                    ),
                });
            }
        }
        Ok(())
    }

    /// How many of `round`'s episodes have no trajectory among `keys` (the store's).
    fn missing_of_round(&self, keys: &std::collections::BTreeSet<TrajKey>, round: u32) -> usize {
        self.round_specs(round)
            .into_iter()
            .filter(|s| !keys.contains(&(round, s.episode_id)))
            .count()
    }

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

    fn beta(&self, round: u32) -> f64 {
        if round == 0 {
            1.0
        } else {
            self.cfg.protocol.dagger_beta.powi(round as i32)
        }
    }

    fn round_over(&self) -> bool {
        let p = &self.cfg.protocol;
        let s = &self.state;
        if s.round == 0 {
            s.epochs_in_round >= p.max_epochs || s.since_best >= p.patience
        } else {
            s.epochs_in_round >= p.dagger_epochs
        }
    }

    /// The episodes of `round`: every training episode for teacher forcing, a seeded draw of
    /// `dagger_episodes` of them for a DAgger round.
    fn round_specs(&self, round: u32) -> Vec<&EpisodeSpec> {
        let all: Vec<&EpisodeSpec> = self.train_specs.iter().collect();
        match (round, self.cfg.protocol.dagger_episodes) {
            (0, _) | (_, None) => all,
            (r, Some(n)) => seeded_subset(all.len(), n, self.cfg.seed, 0xda99_0000 + u64::from(r))
                .into_iter()
                .map(|i| all[i])
                .collect(),
        }
    }

    fn collect_round(
        &self,
        round: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let specs = self.round_specs(round);
        let have: std::collections::BTreeSet<u64> = self
            .store
            .keys()?
            .into_iter()
            .filter(|k| k.0 == round)
            .map(|k| k.1)
            .collect();
        let pending: Vec<&EpisodeSpec> = specs
            .iter()
            .copied()
            .filter(|s| !have.contains(&s.episode_id))
            .collect();
        let total = specs.len();
        let stage = Stage::Collect { round };
        progress(Progress {
            stage,
            done: total - pending.len(),
            total,
            loss: None,
        });
        if pending.is_empty() {
            return Ok(());
        }
        let worlds = load_worlds(&pending, &self.scenes_dir, &self.env)?;
        let policy = if round == 0 {
            None
        } else {
            let last = self.state.last.as_ref().ok_or(ProtocolError::Options {
                field: "state",
                problem: "a DAgger round without a checkpoint".into(),
            })?;
            Some(load_checkpoint(&self.dir.join(last).join("checkpoint.safetensors"))?.0)
        };
        let beta = self.beta(round);
        let started = Instant::now();
        let walk = Walk {
            worlds: &worlds,
            policy: policy.as_ref(),
            round,
            beta,
            stage,
            total,
        };
        let steps = self.collect_into(&self.store, &pending, &walk, progress)?;
        let seconds = started.elapsed().as_secs_f64();
        let stats = self.store.stats()?;
        self.scalars(
            round as usize,
            &[
                (
                    "throughput/collect_episodes_per_s",
                    pending.len() as f64 / seconds.max(1e-9),
                ),
                (
                    "throughput/collect_steps_per_s",
                    steps as f64 / seconds.max(1e-9),
                ),
                ("store/bytes_per_step", stats.bytes_per_step()),
                ("store/trajectories", stats.trajectories as f64),
            ],
        )?;
        self.log(serde_json::json!({
            "event": "collect", "round": round, "beta": beta, "episodes": pending.len(),
            "steps": steps, "seconds": seconds,
            "episodes_per_s": pending.len() as f64 / seconds.max(1e-9),
            "store": stats, "bytes_per_step": stats.bytes_per_step(),
        }))
    }

    /// Walks `pending` as `walk` says, in parallel, committing [`COMMIT_EVERY`] trajectories
    /// at a time into `store`; returns the steps collected.
    fn collect_into(
        &self,
        store: &FeatureStore,
        pending: &[&EpisodeSpec],
        walk: &Walk,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<usize, ProtocolError> {
        let done = AtomicUsize::new(walk.total - pending.len());
        let mut steps = 0;
        for chunk in pending.chunks(COMMIT_EVERY) {
            let trajectories = chunk
                .par_iter()
                .map(|spec| {
                    let t =
                        self.collect_one(spec, walk.worlds, walk.policy, walk.round, walk.beta)?;
                    progress(Progress {
                        stage: walk.stage,
                        done: done.fetch_add(1, Ordering::SeqCst) + 1,
                        total: walk.total,
                        loss: None,
                    });
                    Ok(t)
                })
                .collect::<Result<Vec<Trajectory>, ProtocolError>>()?;
            steps += trajectories.iter().map(|t| t.data.steps()).sum::<usize>();
            store.put_all(&trajectories)?;
        }
        Ok(steps)
    }

    fn collect_one(
        &self,
        spec: &EpisodeSpec,
        worlds: &BTreeMap<String, Arc<World>>,
        policy: Option<&Model>,
        round: u32,
        beta: f64,
    ) -> Result<Trajectory, ProtocolError> {
        let world = worlds
            .get(&spec.scene_id)
            .ok_or_else(|| ProtocolError::Benchmark {
                path: self.scenes_dir.clone(),
                problem: format!(
                    "scene {} of episode {} not loaded",
                    spec.scene_id, spec.episode_id
                ),
            })?;
        let data = match policy {
            None => collect_episode(
                world,
                &self.env,
                spec,
                &self.cfg.model,
                &self.map,
                &self.backbones,
            )?,
            Some(model) => {
                let mut rng = Rng::derive(
                    self.cfg.seed ^ (u64::from(round) << 48),
                    0xda99_e700 ^ spec.episode_id,
                );
                crate::collect_dagger_episode(
                    world,
                    &self.env,
                    spec,
                    model,
                    &self.map,
                    &self.backbones,
                    beta,
                    &mut rng,
                )?
            }
        };
        Ok(Trajectory {
            episode_id: spec.episode_id,
            round,
            beta: beta as f32,
            data,
        })
    }

    /// A trainer from `checkpoint` (weights, Adam, iteration count), or a fresh model.
    fn load_trainer(&self, checkpoint: Option<&String>) -> Result<Trainer, ProtocolError> {
        let tcfg = TrainerConfig {
            lr: self.cfg.protocol.min_lr,
            grad_clip_norm: self.cfg.protocol.grad_clip_norm,
            adam_eps: self.cfg.protocol.adam_eps,
            shards: self.cfg.shards,
            dropout_seed: self.cfg.seed,
            ..TrainerConfig::default()
        };
        let Some(last) = checkpoint else {
            let mut model = self
                .cfg
                .model
                .init(&backend::train_device(), self.cfg.seed)?;
            if let Some(path) = &self.opts.word_embeddings {
                model = model.with_word_embeddings(&load_word_embeddings(path)?)?;
            }
            return Ok(Trainer::from_model(model, tcfg)?);
        };
        let dir = self.dir.join(last);
        let (model, _) = load_checkpoint_on(
            &dir.join("checkpoint.safetensors"),
            &backend::train_device(),
        )?;
        let mut trainer = Trainer::from_model(model, tcfg)?;
        let optim = dir.join(OPTIMIZER);
        if optim.is_file() {
            trainer.load_optimizer(&optim)?;
        }
        let info: serde_json::Value = read_json(&dir.join(TRAINER))?;
        let iteration = info["iteration"]
            .as_u64()
            .ok_or_else(|| ProtocolError::RunFile {
                path: dir.join(TRAINER),
                problem: "no `iteration`".into(),
            })?;
        trainer.set_iteration(iteration as usize);
        Ok(trainer)
    }

    fn train_epoch(&mut self, progress: &(dyn Fn(Progress) + Sync)) -> Result<(), ProtocolError> {
        let epoch = self.state.epochs.len();
        let round = self.state.round;
        let partial = self.state.partial.clone().filter(|p| p.epoch == epoch);
        let mut trainer = match &partial {
            Some(p) => self.load_trainer(Some(&p.checkpoint))?,
            None => self.load_trainer(self.state.last.as_ref())?,
        };
        let mut keys = self.store.keys()?;
        keys.retain(|k| k.0 <= round);
        Rng::derive(self.cfg.seed, 0xe90c_0000 + epoch as u64).shuffle(&mut keys);
        let batches: Vec<_> = keys.chunks(self.cfg.protocol.batch_size).collect();
        let n = batches.len();
        let stage = Stage::Train { epoch, round };
        let started = Instant::now();
        let mut last_save = started;
        let (mut sum, mut steps, mut lr) = (0.0f64, 0usize, 0.0);
        let (first, before, segments) = match &partial {
            Some(p) => {
                (sum, steps) = (p.loss_sum, p.steps);
                self.log(serde_json::json!({
                    "event": "epoch_resumed", "epoch": epoch, "round": round,
                    "batches": p.batches, "of": n, "seconds_before": p.seconds,
                }))?;
                (p.batches, p.seconds, p.segments + 1)
            }
            None => (0, 0.0, 1),
        };
        for (b, chunk) in batches.iter().enumerate().skip(first) {
            lr = self.cfg.protocol.lr_at(epoch as f64 + b as f64 / n as f64);
            trainer.set_lr(Some(lr));
            let data: Vec<_> = self
                .store
                .get_all(chunk)?
                .into_iter()
                .map(|t| t.data)
                .collect();
            steps += data.iter().map(|d| d.steps()).sum::<usize>();
            let loss = trainer.train_step(&data)?;
            sum += f64::from(loss);
            self.scalars(
                trainer.iteration(),
                &[("train/loss", f64::from(loss)), ("train/lr", lr)],
            )?;
            self.log(serde_json::json!({
                "event": "iteration", "epoch": epoch, "round": round,
                "iteration": trainer.iteration(), "loss": loss, "lr": lr,
            }))?;
            let due = self
                .opts
                .save_every
                .is_some_and(|every| last_save.elapsed() >= every);
            if due && b + 1 < n {
                self.save_partial(
                    &trainer,
                    PartialEpoch {
                        epoch,
                        batches: b + 1,
                        checkpoint: format!("{CHECKPOINTS_DIR}/partial_{epoch:03}_{:06}", b + 1),
                        loss_sum: sum,
                        steps,
                        seconds: before + started.elapsed().as_secs_f64(),
                        segments,
                    },
                )?;
                last_save = Instant::now();
            }
            progress(Progress {
                stage,
                done: b + 1,
                total: n,
                loss: Some(loss),
            });
        }
        let seconds = before + started.elapsed().as_secs_f64();
        let mean_loss = sum / n.max(1) as f64;
        self.scalars(
            epoch,
            &[
                ("train/epoch_mean_loss", mean_loss),
                (
                    "throughput/train_steps_per_s",
                    steps as f64 / seconds.max(1e-9),
                ),
            ],
        )?;
        let name = checkpoint_name(epoch);
        let info = serde_json::json!({
            "epoch": epoch, "round": round, "iteration": trainer.iteration(),
        });
        self.write_checkpoint(&name, &trainer.inference_model(), Some(&trainer), &info)?;
        self.log(serde_json::json!({
            "event": "epoch", "epoch": epoch, "round": round, "iterations": n,
            "mean_loss": mean_loss, "seconds": seconds, "segments": segments,
            "steps_per_s": steps as f64 / seconds.max(1e-9),
        }))?;
        let mut state = self.state.clone();
        state.partial = None;
        state.epochs.push(EpochResult {
            epoch,
            round,
            iterations: n,
            mean_loss,
            last_lr: lr,
            val: None,
            diagnostics: None,
        });
        state.epochs_in_round += 1;
        state.last = Some(name);
        self.commit(state)
    }

    /// Commits a mid-epoch checkpoint: written whole under a new name, then named by the state
    /// (the previous one is removed by the commit).
    fn save_partial(&mut self, trainer: &Trainer, p: PartialEpoch) -> Result<(), ProtocolError> {
        let info = serde_json::json!({
            "epoch": p.epoch, "round": self.state.round, "iteration": trainer.iteration(),
            "batches": p.batches,
        });
        self.write_checkpoint(
            &p.checkpoint,
            &trainer.inference_model(),
            Some(trainer),
            &info,
        )?;
        let mut state = self.state.clone();
        state.partial = Some(p);
        self.commit(state)
    }

    fn validate_last(&mut self, progress: &(dyn Fn(Progress) + Sync)) -> Result<(), ProtocolError> {
        let mut state = self.state.clone();
        let Some(current) = state.epochs.last_mut() else {
            return Ok(());
        };
        let epoch = current.epoch;
        let weights = self
            .dir
            .join(checkpoint_name(epoch))
            .join("checkpoint.safetensors");
        let (model, _) = load_checkpoint(&weights)?;
        let diagnostics = self.diagnose(&model, epoch, progress)?;
        let digest = file_digest(&weights)?;
        let agent = LearnedAgent::new(
            model,
            self.backbones.clone(),
            &self.cfg.map,
            &self.cfg.env,
            serde_json::json!({"run_epoch": epoch, "weights_fnv1a": digest}),
        )?;
        let out_dir = self.dir.join(format!("val/epoch_{epoch:03}"));
        let opts = EvalOptions {
            split_file: self.val_split.clone(),
            gt_file: None,
            scenes_dir: self.scenes_dir.clone(),
            env: agent.env_config().clone(),
            agent: Arc::new(agent.clone()),
            seed: self.cfg.seed,
            out_dir,
            metrics: MetricsConfig::default(),
            render_all: false,
            shard: None,
        };
        let started = Instant::now();
        let stage = Stage::Validate { epoch };
        let batch = self.cfg.protocol.eval_batch;
        let stats = evaluate_batched(&opts, Arc::new(agent), batch, &|done, total| {
            progress(Progress {
                stage,
                done,
                total,
                loss: None,
            })
        })?;
        let seconds = started.elapsed().as_secs_f64();
        self.scalars(
            epoch,
            &[
                ("val_seen/SR", stats.mean.success),
                ("val_seen/SPL", stats.mean.spl),
                ("val_seen/nDTW", stats.mean.ndtw),
                ("val_seen/NE", stats.mean.distance_to_goal),
                ("val_seen/OS", stats.mean.oracle_success),
                ("val_seen/TL", stats.mean.path_length),
                (
                    "throughput/val_episodes_per_s",
                    stats.num_episodes as f64 / seconds.max(1e-9),
                ),
            ],
        )?;
        self.log(serde_json::json!({
            "event": "validation", "epoch": epoch, "stats": stats, "seconds": seconds,
            "episodes_per_s": stats.num_episodes as f64 / seconds.max(1e-9),
        }))?;
        current.val = Some(stats);
        current.diagnostics = Some(diagnostics);
        let best = state.best.and_then(|b| state.epochs_val(b)).copied();
        let p = &self.cfg.protocol;
        after_validation(
            &mut state,
            best.as_ref(),
            epoch,
            &stats,
            p.patience,
            p.max_epochs,
        );
        self.commit(state)
    }

    /// The teacher-forced diagnostics of `model` (an epoch's weights), logged and written to
    /// TensorBoard (`diag/train/...`, `diag/val_seen/...`). The first call collects the
    /// expert's trajectories of the validation episodes into `val_store.redb` (resumable: a
    /// killed collection keeps what it committed).
    fn diagnose(
        &self,
        model: &Model,
        epoch: usize,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<EpochDiagnostics, ProtocolError> {
        let started = Instant::now();
        let mut keys = self.store.keys()?;
        keys.retain(|k| k.0 <= self.state.round);
        keys.sort_unstable();
        let sample = seeded_subset(keys.len(), DIAGNOSTIC_EPISODES, self.cfg.seed, 0xd1a6_0000);
        let keys: Vec<_> = sample.into_iter().map(|i| keys[i]).collect();
        let train: Vec<_> = self
            .store
            .get_all(&keys)?
            .into_iter()
            .map(|t| t.data)
            .collect();
        let val = self.val_trajectories(progress)?;
        let batch = self.cfg.protocol.batch_size;
        let d = EpochDiagnostics {
            train: teacher_forced(model, &train, batch)?,
            val_seen: teacher_forced(model, &val, batch)?,
        };
        let mut scalars = d.train.scalars("diag/train");
        scalars.extend(d.val_seen.scalars("diag/val_seen"));
        let named: Vec<(&str, f64)> = scalars.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        self.scalars(epoch, &named)?;
        self.log(serde_json::json!({
            "event": "diagnostics", "epoch": epoch, "train": d.train, "val_seen": d.val_seen,
            "seconds": started.elapsed().as_secs_f64(),
        }))?;
        Ok(d)
    }

    /// The expert's trajectories of the validation episodes, collected into `val_store.redb`
    /// the first time (the same observations as the training store's round 0).
    fn val_trajectories(
        &self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Vec<sasra_model::EpisodeData>, ProtocolError> {
        let mut identity = self.store_identity.clone();
        if let Some(obj) = identity.as_object_mut() {
            obj.insert("split".into(), self.cfg.benchmark.val_seen.clone().into());
            obj.insert(
                "val_episodes".into(),
                serde_json::json!(self.cfg.protocol.val_episodes),
            );
        }
        let store = FeatureStore::open(&self.dir.join(VAL_STORE_FILE), &identity)?;
        let specs = pick_train(&self.val_split, None, self.cfg.seed)?;
        let have: std::collections::BTreeSet<u64> =
            store.keys()?.into_iter().map(|k| k.1).collect();
        let pending: Vec<&EpisodeSpec> = specs
            .iter()
            .filter(|s| !have.contains(&s.episode_id))
            .collect();
        if !pending.is_empty() {
            let worlds = load_worlds(&pending, &self.scenes_dir, &self.env)?;
            let walk = Walk {
                worlds: &worlds,
                policy: None,
                round: 0,
                beta: 1.0,
                stage: Stage::CollectVal,
                total: specs.len(),
            };
            self.collect_into(&store, &pending, &walk, progress)?;
        }
        let keys: Vec<_> = specs.iter().map(|s| (0, s.episode_id)).collect();
        Ok(store.get_all(&keys)?.into_iter().map(|t| t.data).collect())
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

/// The training episodes: all of the split, or a seeded subset of `n` in file order.
fn pick_train(file: &Path, n: Option<usize>, seed: u64) -> Result<Vec<EpisodeSpec>, ProtocolError> {
    let dataset = read_dataset(file)?;
    if dataset.episodes.is_empty() {
        return Err(ProtocolError::Benchmark {
            path: file.to_path_buf(),
            problem: "no episodes to train on".into(),
        });
    }
    let len = dataset.episodes.len();
    let idx = match n {
        Some(n) => seeded_subset(len, n, seed, 0x7a41_0000),
        None => (0..len).collect(),
    };
    idx.into_iter()
        .map(|i| episode_spec(&dataset.episodes[i]).map_err(ProtocolError::from))
        .collect()
}

/// `n` of the indices `0..len` (all when `n >= len`), drawn by a seeded shuffle (`label` keeps
/// the draws of different uses apart), in ascending order.
fn seeded_subset(len: usize, n: usize, seed: u64, label: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..len).collect();
    Rng::derive(seed, label).shuffle(&mut idx);
    idx.truncate(n.min(len));
    idx.sort_unstable();
    idx
}

/// The validation subset of a run: `n` episodes of val_seen as [`write_split_subset`] draws
/// them, in `<dir>/val_seen/`.
fn write_val_subset(
    file: &Path,
    dir: &Path,
    n: usize,
    seed: u64,
) -> Result<PathBuf, ProtocolError> {
    let out = dir.join("val_seen").join("val_seen.json.gz");
    write_split_subset(file, &out, n, seed, 0x7a15_0000)?;
    Ok(out)
}

/// Writes `n` episodes of the split `file` (all when it has no more) and their ground truth
/// to `out` (and `out`'s `_gt` beside it): a seeded draw (`label` keeps different uses apart),
/// in the split's order. Same inputs, same bytes.
///
/// # Errors
/// An unreadable split or ground truth, or a file that cannot be written, named.
pub fn write_split_subset(
    file: &Path,
    out: &Path,
    n: usize,
    seed: u64,
    label: u64,
) -> Result<(), ProtocolError> {
    let mut dataset = read_dataset(file)?;
    let gt = read_ground_truth(&sasra_data::ground_truth_path(file))?;
    let idx = seeded_subset(dataset.episodes.len(), n, seed, label);
    let episodes = std::mem::take(&mut dataset.episodes);
    dataset.episodes = idx.iter().map(|&i| episodes[i].clone()).collect();
    let ids: std::collections::BTreeSet<u64> =
        dataset.episodes.iter().map(|e| e.episode_id).collect();
    let gt: sasra_data::GroundTruthMap = gt.into_iter().filter(|(k, _)| ids.contains(k)).collect();
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    write_dataset(&dataset, out)?;
    write_ground_truth(&gt, &sasra_data::ground_truth_path(out))?;
    Ok(())
}

/// Points `<dir>/<name>` at `target` (relative to `dir`), replacing the link atomically.
fn link(dir: &Path, name: &str, target: &str) -> Result<(), ProtocolError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.link-tmp"));
    let _ = std::fs::remove_file(&tmp);
    #[cfg(unix)]
    std::os::unix::fs::symlink(target, &tmp).map_err(io(&tmp))?;
    #[cfg(not(unix))]
    {
        let _ = target;
        return Err(ProtocolError::Options {
            field: "platform",
            problem: "run directories need symbolic links (unix)".into(),
        });
    }
    std::fs::rename(&tmp, &path).map_err(io(&path))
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
