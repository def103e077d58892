//! `sasra pretrain`: the visual encoders of a model preset trained on targets the simulator
//! gives for free, from frames at navigable poses of the benchmark's train houses, and measured
//! on frames of its val_unseen houses (never seen in pretraining) against the same heads
//! trained on the frozen random encoders (a linear probe of random features).
//!
//! A run directory:
//!
//! ```text
//! <out>/pretrain.json                 what the run computes (refused when a re-run differs)
//! <out>/state.json                    epochs done (the commit point)
//! <out>/checkpoints/epoch_NNN/{pretrained,probe}/   net.safetensors, optimizer.bpk
//! <out>/log.jsonl                     one line per epoch and arm: the heads' mean losses
//! <out>/results.json                  held-out metrics with 95% intervals, and the differences
//! <out>/backbones.safetensors         the pretrained encoders (`sasra train --backbones`)
//! ```
//!
//! Frames are rendered again on each run (seeded per frame, so the same frames), not stored;
//! a killed run redoes only its epoch in flight and ends with the same bytes.

pub mod frames;

use frames::Frame;
use sasra_env::{EnvConfig, World};
use sasra_model::pretrain::{
    Predictions, PretrainNet, PretrainTrainer, LAYOUT_CELLS, PATCH_CELLS, PATCH_CLASSES, RAYS,
    ROOM_TYPES,
};
use sasra_model::{backend, ModelConfig, ModelError};
use sasra_scene::Rng;
use sasra_stats::{bootstrap_statistic, Interval};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a pretraining run is.
#[derive(Clone, Debug)]
pub struct PretrainOptions {
    /// A benchmark directory: `train/`, `val_unseen/`, `scenes/`.
    pub bench_dir: PathBuf,
    pub out_dir: PathBuf,
    /// The model whose encoders are pretrained (its preset fixes their shapes and image sizes).
    pub model: ModelConfig,
    pub env: EnvConfig,
    /// Training frames (over the train houses) and held-out frames (over val_unseen's).
    pub frames: usize,
    pub val_frames: usize,
    pub epochs: usize,
    pub batch_size: usize,
    pub lr: f64,
    /// Seeds the encoders (the same random encoders a training run of this seed draws), the
    /// heads, the poses and the order.
    pub seed: u64,
}

/// Where a run is, for progress bars.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub stage: Stage,
    pub done: usize,
    pub total: usize,
    pub loss: Option<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    RenderTrain,
    RenderVal,
    Epoch(usize),
    Evaluate,
}

#[derive(Debug, thiserror::Error)]
pub enum PretrainError {
    #[error("--{field}: {problem}")]
    Options {
        field: &'static str,
        problem: String,
    },
    #[error("{path}: {problem}")]
    Run { path: PathBuf, problem: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Data(#[from] sasra_data::DataError),
    #[error(transparent)]
    Eval(#[from] sasra_eval::EvalError),
    #[error(transparent)]
    Scene(#[from] sasra_scene::SceneError),
}

const STATE_FILE: &str = "state.json";
const IDENTITY_FILE: &str = "pretrain.json";
const RESULTS_FILE: &str = "results.json";
const LOG_FILE: &str = "log.jsonl";
/// The pretrained encoders, as `sasra train --backbones` reads them.
pub const BACKBONES_FILE: &str = "backbones.safetensors";
const ARMS: [(&str, bool); 2] = [("pretrained", true), ("probe", false)];
const RESAMPLES: usize = 1000;
/// A class counts in the macro F1 when at least this many held-out cells hold it.
const MIN_POSITIVES: usize = 10;

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct State {
    epochs: usize,
}

/// One held-out metric: each arm's value and the paired difference (pretrained - probe), each
/// with its 95% bootstrap interval over the held-out frames.
#[derive(Clone, Debug, Serialize)]
pub struct Metric {
    pub pretrained: Interval,
    pub probe: Interval,
    pub difference: Interval,
}

/// What a finished run measured.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub train_frames: usize,
    pub val_frames: usize,
    pub train_houses: usize,
    pub val_unseen_houses: usize,
    pub metrics: BTreeMap<&'static str, Metric>,
    /// Classes the patch F1 averages over (those with enough held-out cells).
    pub patch_classes_scored: Vec<usize>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PretrainError + '_ {
    move |source| PretrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn write_json(path: &Path, value: &impl Serialize) -> Result<(), PretrainError> {
    let text = serde_json::to_string_pretty(value).unwrap_or_default() + "\n";
    Ok(sasra_scene::write_atomic(path, text.as_bytes())?)
}

/// The houses a split's episodes walk through, built once each, in scene-id order.
fn split_worlds(
    bench: &Path,
    split: &str,
    env: &EnvConfig,
) -> Result<Vec<Arc<World>>, PretrainError> {
    let file = bench.join(split).join(format!("{split}.json.gz"));
    let dataset = sasra_data::read_dataset(&file)?;
    let mut first: BTreeMap<&str, &sasra_data::Episode> = BTreeMap::new();
    for e in &dataset.episodes {
        first.entry(e.scene_id.as_str()).or_insert(e);
    }
    let specs = first
        .values()
        .map(|e| sasra_eval::episode_spec(e))
        .collect::<Result<Vec<_>, _>>()?;
    let refs: Vec<&sasra_env::EpisodeSpec> = specs.iter().collect();
    let worlds = sasra_eval::load_worlds(&refs, &bench.join("scenes"), env)?;
    if worlds.is_empty() {
        return Err(PretrainError::Run {
            path: file,
            problem: "no episodes, so no houses to render".into(),
        });
    }
    Ok(worlds.into_values().collect())
}

fn validate(o: &PretrainOptions) -> Result<(), PretrainError> {
    let bad = |field, problem: &str| {
        Err(PretrainError::Options {
            field,
            problem: problem.into(),
        })
    };
    if o.frames == 0 {
        return bad("frames", "expected at least 1");
    }
    if o.val_frames == 0 {
        return bad("val-frames", "expected at least 1");
    }
    if o.epochs == 0 {
        return bad("epochs", "expected at least 1");
    }
    if o.batch_size == 0 {
        return bad("batch-size", "expected at least 1");
    }
    if !(o.lr.is_finite() && o.lr > 0.0) {
        return bad("lr", "expected a positive number");
    }
    Ok(())
}

/// Runs (or resumes) a pretraining run and returns its held-out report.
///
/// # Errors
/// Bad options, a run directory made with other options (the field named), a benchmark that
/// cannot be read, or a file that cannot be written.
pub fn pretrain(
    o: &PretrainOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Report, PretrainError> {
    validate(o)?;
    let dir = &o.out_dir;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let env = sasra_agent::env_config_for(&o.model, &o.env);
    let digest = |split: &str| {
        sasra_model::file_digest(&o.bench_dir.join(split).join(format!("{split}.json.gz")))
    };
    let identity = serde_json::json!({
        "model": o.model, "rgb_size_px": env.rgb_size_px, "depth_size_px": env.depth_size_px,
        "frames": o.frames, "val_frames": o.val_frames, "epochs": o.epochs,
        "batch_size": o.batch_size, "lr": o.lr, "seed": o.seed,
        "benchmark": {"train": digest("train")?, "val_unseen": digest("val_unseen")?},
    });
    let id_file = dir.join(IDENTITY_FILE);
    if id_file.is_file() {
        let text = std::fs::read_to_string(&id_file).map_err(io(&id_file))?;
        let stored: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| PretrainError::Run {
                path: id_file.clone(),
                problem: format!("not JSON: {e}"),
            })?;
        if let Some(field) = identity
            .as_object()
            .and_then(|m| m.iter().find(|(k, v)| stored.get(k.as_str()) != Some(*v)))
            .map(|(k, _)| k.clone())
        {
            return Err(PretrainError::Run {
                path: id_file,
                problem: format!(
                    "this run was made with another `{field}` ({} here, {} now); use another --out",
                    stored.get(&field).unwrap_or(&serde_json::Value::Null),
                    identity[&field]
                ),
            });
        }
    } else {
        write_json(&id_file, &identity)?;
    }

    let train_worlds = split_worlds(&o.bench_dir, "train", &env)?;
    let val_worlds = split_worlds(&o.bench_dir, "val_unseen", &env)?;
    let render = |stage, worlds: &[Arc<World>], n, label| {
        frames::frames(worlds, &env, n, o.seed, label, &|done, total| {
            progress(Progress {
                stage,
                done,
                total,
                loss: None,
            })
        })
    };
    let train = render(Stage::RenderTrain, &train_worlds, o.frames, 0x9f00_0000);
    let val = render(Stage::RenderVal, &val_worlds, o.val_frames, 0x9f10_0000);

    let state_file = dir.join(STATE_FILE);
    let state: State = if state_file.is_file() {
        let text = std::fs::read_to_string(&state_file).map_err(io(&state_file))?;
        serde_json::from_str(&text).map_err(|e| PretrainError::Run {
            path: state_file.clone(),
            problem: format!("not a pretraining state: {e}"),
        })?
    } else {
        State::default()
    };
    let checkpoint = |epoch: usize, arm: &str| {
        dir.join("checkpoints")
            .join(format!("epoch_{epoch:03}"))
            .join(arm)
    };
    // Every epoch starts from the files the last one wrote (killed in between or not), so a
    // resumed run computes what an uninterrupted one does.
    let trainers_after = |epochs: usize| -> Result<Vec<PretrainTrainer>, PretrainError> {
        let mut out = Vec::new();
        for (arm, learn) in ARMS {
            let net = PretrainNet::new(&o.model, &backend::cpu(), o.seed, learn)?;
            let mut t = PretrainTrainer::new(net, o.lr);
            if epochs > 0 {
                t.load(&checkpoint(epochs - 1, arm))?;
            }
            out.push(t);
        }
        Ok(out)
    };
    let log_file = dir.join(LOG_FILE);
    for epoch in state.epochs.min(o.epochs)..o.epochs {
        let mut trainers = trainers_after(epoch)?;
        let mut order: Vec<usize> = (0..train.len()).collect();
        Rng::derive(o.seed, 0x9f20_0000 + epoch as u64).shuffle(&mut order);
        let batches: Vec<&[usize]> = order.chunks(o.batch_size).collect();
        let mut sums = vec![[0f64; 4]; ARMS.len()];
        for (b, idx) in batches.iter().enumerate() {
            let obs: Vec<_> = idx.iter().map(|&i| train[i].obs()).collect();
            let targets: Vec<_> = idx.iter().map(|&i| train[i].targets.clone()).collect();
            let mut shown = 0.0;
            for (t, sum) in trainers.iter_mut().zip(sums.iter_mut()) {
                let l = t.step(&obs, &targets)?;
                for (s, v) in sum.iter_mut().zip([l.patch, l.room, l.layout, l.rays]) {
                    *s += f64::from(v);
                }
                if shown == 0.0 {
                    shown = l.total();
                }
            }
            progress(Progress {
                stage: Stage::Epoch(epoch),
                done: b + 1,
                total: batches.len(),
                loss: Some(shown),
            });
        }
        for ((arm, _), t) in ARMS.iter().zip(&trainers) {
            let target = checkpoint(epoch, arm);
            let tmp = target.with_file_name(format!(".{arm}.tmp"));
            let _ = std::fs::remove_dir_all(&tmp);
            std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
            t.save(&tmp)?;
            let _ = std::fs::remove_dir_all(&target);
            std::fs::rename(&tmp, &target).map_err(io(&target))?;
        }
        let mut lines = String::new();
        for ((arm, _), sum) in ARMS.iter().zip(&sums) {
            let n = batches.len().max(1) as f64;
            let line = serde_json::json!({
                "event": "epoch", "epoch": epoch, "arm": arm,
                "patch_loss": sum[0] / n, "room_loss": sum[1] / n,
                "layout_loss": sum[2] / n, "ray_loss": sum[3] / n,
            });
            lines += &format!("{line}\n");
        }
        append(&log_file, &lines)?;
        write_json(&state_file, &State { epochs: epoch + 1 })?;
        if epoch > 0 {
            let old = dir
                .join("checkpoints")
                .join(format!("epoch_{:03}", epoch - 1));
            let _ = std::fs::remove_dir_all(old);
        }
    }

    let trainers = trainers_after(o.epochs)?;
    let mut preds = Vec::new();
    for t in &trainers {
        preds.push(predict(t, &val, &|done, total| {
            progress(Progress {
                stage: Stage::Evaluate,
                done,
                total,
                loss: None,
            })
        })?);
    }
    let report = score(&val, &preds[0], &preds[1], o.seed);
    let report = Report {
        train_frames: train.len(),
        train_houses: train_worlds.len(),
        val_unseen_houses: val_worlds.len(),
        ..report
    };
    trainers[0].backbones().save(&dir.join(BACKBONES_FILE))?;
    write_json(&dir.join(RESULTS_FILE), &report)?;
    Ok(report)
}

/// Appends `text` (whole lines) to the log in one write.
fn append(path: &Path, text: &str) -> Result<(), PretrainError> {
    use std::io::Write as _;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(io(path))?;
    f.write_all(text.as_bytes()).map_err(io(path))
}

fn predict(
    t: &PretrainTrainer,
    frames: &[Frame],
    progress: &dyn Fn(usize, usize),
) -> Result<Predictions, PretrainError> {
    let mut out = Predictions::default();
    let mut done = 0;
    for chunk in frames.chunks(64) {
        let obs: Vec<_> = chunk.iter().map(Frame::obs).collect();
        let p = t.predict(&obs)?;
        out.patch.extend(p.patch);
        out.room.extend(p.room);
        out.layout.extend(p.layout);
        out.rays.extend(p.rays);
        done += chunk.len();
        progress(done, frames.len());
    }
    Ok(out)
}

/// A held-out metric of the frames a resample drew.
type Stat<'a> = dyn Fn(&Counts, &[usize]) -> f64 + 'a;

/// Per-frame counts a metric is made of, so a bootstrap resample only sums them.
struct Counts {
    /// `[frame][class] -> (tp, fp, fn)` of the patch head at 0.5.
    patch: Vec<[u32; 3]>,
    /// `(intersection, union)` of the navigable cells ahead, and correct cells.
    layout: Vec<[u32; 3]>,
    /// Room: `Some(correct)` for a frame in a room.
    room: Vec<Option<bool>>,
    /// Mean absolute free-distance error (m).
    rays: Vec<f64>,
}

fn counts(frames: &[Frame], p: &Predictions) -> Counts {
    let cells = PATCH_CELLS;
    let mut c = Counts {
        patch: Vec::with_capacity(frames.len() * PATCH_CLASSES),
        layout: Vec::with_capacity(frames.len()),
        room: Vec::with_capacity(frames.len()),
        rays: Vec::with_capacity(frames.len()),
    };
    for (i, f) in frames.iter().enumerate() {
        let pp = &p.patch[i * PATCH_CLASSES * cells..(i + 1) * PATCH_CLASSES * cells];
        for k in 0..PATCH_CLASSES {
            let mut t = [0u32; 3];
            for cell in 0..cells {
                let (y, yhat) = (
                    f.targets.patch[k * cells + cell] > 0.5,
                    pp[k * cells + cell] > 0.5,
                );
                match (y, yhat) {
                    (true, true) => t[0] += 1,
                    (false, true) => t[1] += 1,
                    (true, false) => t[2] += 1,
                    _ => {}
                }
            }
            c.patch.push(t);
        }
        let pl = &p.layout[i * LAYOUT_CELLS..(i + 1) * LAYOUT_CELLS];
        let mut l = [0u32; 3];
        for (y, yhat) in f.targets.layout.iter().zip(pl) {
            let (y, yhat) = (*y > 0.5, *yhat > 0.5);
            l[0] += u32::from(y && yhat);
            l[1] += u32::from(y || yhat);
            l[2] += u32::from(y == yhat);
        }
        c.layout.push(l);
        let pr = &p.room[i * ROOM_TYPES..(i + 1) * ROOM_TYPES];
        let best = (0..ROOM_TYPES)
            .max_by(|&a, &b| pr[a].total_cmp(&pr[b]))
            .unwrap_or(0);
        c.room.push(f.targets.room.map(|r| r == best));
        let prays = &p.rays[i * RAYS..(i + 1) * RAYS];
        let err: f64 = f
            .targets
            .rays
            .iter()
            .zip(prays)
            .map(|(y, yhat)| f64::from((y - yhat).abs() * frames::RAY_REACH_M))
            .sum();
        c.rays.push(err / RAYS as f64);
    }
    c
}

/// The held-out metrics of both arms with bootstrap intervals over the frames (the same
/// resamples for both, so their difference is paired).
fn score(frames: &[Frame], pre: &Predictions, probe: &Predictions, seed: u64) -> Report {
    let n = frames.len();
    let (a, b) = (counts(frames, pre), counts(frames, probe));
    let scored: Vec<usize> = (0..PATCH_CLASSES)
        .filter(|&k| {
            frames
                .iter()
                .map(|f| {
                    f.targets.patch[k * PATCH_CELLS..(k + 1) * PATCH_CELLS]
                        .iter()
                        .filter(|&&y| y > 0.5)
                        .count()
                })
                .sum::<usize>()
                >= MIN_POSITIVES
        })
        .collect();
    let f1 = |c: &Counts, idx: &[usize]| {
        let mut sum = 0.0;
        for &k in &scored {
            let mut t = [0u64; 3];
            for &i in idx {
                let x = c.patch[i * PATCH_CLASSES + k];
                for j in 0..3 {
                    t[j] += u64::from(x[j]);
                }
            }
            let denom = (2 * t[0] + t[1] + t[2]) as f64;
            sum += if denom > 0.0 {
                2.0 * t[0] as f64 / denom
            } else {
                0.0
            };
        }
        sum / scored.len().max(1) as f64
    };
    let iou = |c: &Counts, idx: &[usize]| {
        let (i, u) = idx.iter().fold((0u64, 0u64), |(i, u), &k| {
            (i + u64::from(c.layout[k][0]), u + u64::from(c.layout[k][1]))
        });
        i as f64 / u.max(1) as f64
    };
    let cell_acc = |c: &Counts, idx: &[usize]| {
        let ok: u64 = idx.iter().map(|&k| u64::from(c.layout[k][2])).sum();
        ok as f64 / (idx.len() * LAYOUT_CELLS).max(1) as f64
    };
    let room = |c: &Counts, idx: &[usize]| {
        let (ok, all) = idx
            .iter()
            .fold((0usize, 0usize), |(ok, all), &k| match c.room[k] {
                Some(r) => (ok + usize::from(r), all + 1),
                None => (ok, all),
            });
        ok as f64 / all.max(1) as f64
    };
    let rays = |c: &Counts, idx: &[usize]| {
        idx.iter().map(|&k| c.rays[k]).sum::<f64>() / idx.len().max(1) as f64
    };
    let stats: [(&'static str, &Stat); 5] = [
        ("patch_class_macro_f1", &f1),
        ("layout_navigable_iou", &iou),
        ("layout_cell_accuracy", &cell_acc),
        ("room_type_accuracy", &room),
        ("free_distance_mae_m", &rays),
    ];
    let mut metrics = BTreeMap::new();
    for (i, (name, stat)) in stats.iter().enumerate() {
        let s = seed ^ (0x5c0e_0000 + i as u64);
        metrics.insert(
            *name,
            Metric {
                pretrained: bootstrap_statistic(n, RESAMPLES, s, |idx| stat(&a, idx)),
                probe: bootstrap_statistic(n, RESAMPLES, s, |idx| stat(&b, idx)),
                difference: bootstrap_statistic(n, RESAMPLES, s, |idx| {
                    stat(&a, idx) - stat(&b, idx)
                }),
            },
        );
    }
    Report {
        train_frames: 0,
        val_frames: n,
        train_houses: 0,
        val_unseen_houses: 0,
        metrics,
        patch_classes_scored: scored,
    }
}
