//! `sasra train`: the paper's protocol into a resumable run directory (`--bench`), or a fixed
//! number of teacher-forcing iterations on the first episodes of a split (`--split`).

use crate::args::{BackboneArg, ModelPresetArg, TrainArgs};
use anyhow::{bail, Result};
use sasra_agent::{train, Progress, TrainOptions};
use sasra_env::EnvConfig;
use sasra_map::MapConfig;
use sasra_model::config::BackboneKind;
use sasra_model::{
    backend, Ablation, Backbones, MapPosition, ModelConfig, ModelKind, Preset, TrainerConfig,
};
use sasra_protocol::{ProtocolConfig, Regime, RunOptions, Stage};

pub fn run(a: &TrainArgs) -> Result<()> {
    let model = with_backbone(
        ModelConfig {
            map_position: MapPosition::from_name(&a.map_position)?,
            progress_monitor: a.progress_monitor,
            ..prev_action(
                model_config(&a.model, a.ablation.as_deref(), a.preset)?,
                a.prev_action,
            )?
        },
        a.backbone,
    );
    model.validate()?;
    if model.backbone != BackboneKind::ResNet50
        && (a.rgb_weights.is_some() || a.depth_weights.is_some())
    {
        bail!("--rgb-weights and --depth-weights are torchvision ResNet-50 weights: add --backbone resnet50");
    }
    match (&a.bench, &a.split) {
        (Some(bench), None) => protocol(a, bench, model),
        (None, Some(_)) => fixed_iterations(a, model),
        _ => bail!(
            "say what to train on: --bench <dir> (the protocol) or --split <dir> --scenes <dir> --iterations N (fixed iterations)"
        ),
    }
}

/// The config with `--prev-action`, refused for the models that always read it.
fn prev_action(model: ModelConfig, asked: bool) -> Result<ModelConfig> {
    if !asked {
        return Ok(model);
    }
    if model.use_prev_action {
        bail!(
            "--prev-action is for seq2seq and seq2seq-sm (VLN-CE's SEQ2SEQ.use_prev_action); {} always reads the previous action",
            model.kind.name()
        );
    }
    Ok(ModelConfig {
        use_prev_action: true,
        ..model
    })
}

/// The config with `--backbone`: resnet50 gives 2048 RGB channels (its last stage's width).
fn with_backbone(model: ModelConfig, backbone: BackboneArg) -> ModelConfig {
    match backbone {
        BackboneArg::SmallCnn => model,
        BackboneArg::Resnet50 => ModelConfig {
            backbone: BackboneKind::ResNet50,
            rgb_channels: 2048,
            ..model
        },
    }
}

/// `--rgb-weights` / `--depth-weights` converted to the backbones' own layout in a temporary
/// file, which the protocol copies into the run (the same files and seed give the same bytes,
/// so a resumed run checks them as it checks --backbones). `None` without either flag.
fn imported_backbones(a: &TrainArgs, model: &ModelConfig) -> Result<Option<tempfile::TempPath>> {
    if a.rgb_weights.is_none() && a.depth_weights.is_none() {
        return Ok(None);
    }
    let backbones = Backbones::new(model, &backend::cpu(), a.seed)?
        .load_torchvision(a.rgb_weights.as_deref(), a.depth_weights.as_deref())?;
    let file = tempfile::Builder::new()
        .prefix("sasra-backbones-")
        .suffix(".safetensors")
        .tempfile()?
        .into_temp_path();
    backbones.save(&file)?;
    Ok(Some(file))
}

/// `--save-every` minutes as the protocol's interval; a negative or non-finite count is refused.
fn save_every(minutes: f64) -> Result<Option<std::time::Duration>> {
    if !minutes.is_finite() || minutes < 0.0 {
        bail!("--save-every {minutes}: expected minutes, 0 or more (0: after every iteration)");
    }
    Ok(Some(std::time::Duration::from_secs_f64(minutes * 60.0)))
}

fn protocol(a: &TrainArgs, bench: &std::path::Path, model: ModelConfig) -> Result<()> {
    let imported = imported_backbones(a, &model)?;
    let protocol = ProtocolConfig {
        regime: Regime::from_name(&a.regime)?,
        batch_size: a.batch_size,
        max_epochs: a.max_epochs,
        patience: a.patience,
        min_lr: a.min_lr,
        max_lr: a.max_lr,
        lr_cycle_epochs: a.lr_cycle_epochs,
        grad_clip_norm: (a.grad_clip > 0.0).then_some(a.grad_clip),
        adam_eps: a.adam_eps,
        dagger_rounds: a.dagger_rounds,
        dagger_beta: a.dagger_beta,
        dagger_epochs: a.dagger_epochs,
        dagger_episodes: a.dagger_episodes,
        train_episodes: a.train_episodes,
        val_episodes: a.val_episodes,
        eval_batch: a.eval_batch,
    };
    let opts = RunOptions {
        bench_dir: bench.to_path_buf(),
        out_dir: a.out.clone(),
        model,
        map: MapConfig::default(),
        env: EnvConfig::default(),
        protocol,
        seed: a.seed,
        word_embeddings: a.embeddings.clone(),
        start_checkpoint: a.from.clone(),
        backbones: match &imported {
            Some(file) => Some(file.to_path_buf()),
            None => a.backbones.clone(),
        },
        shards: a.shards,
        store_from: a.store_from.clone(),
        save_every: save_every(a.save_every)?,
    };
    let report = run_protocol(&opts)?;
    match (&report.best_epoch, &report.best) {
        (Some(epoch), Some(best)) => say!(
            "{} epochs{}; best epoch {epoch}: val_seen SR {:.3}, SPL {:.3}, nDTW {:.3}, NE {:.2} m ({} episodes)",
            report.epochs,
            if report.stopped_early { " (teacher forcing stopped early)" } else { "" },
            best.mean.success,
            best.mean.spl,
            best.mean.ndtw,
            best.mean.distance_to_goal,
            best.num_episodes
        ),
        _ => say!("{} epochs; nothing validated", report.epochs),
    }
    say!(
        "store: {} trajectories, {} steps, {:.0} bytes per step ({:.1} MB file)",
        report.store.trajectories,
        report.store.steps,
        report.store.bytes_per_step(),
        report.store.file_bytes as f64 / 1e6
    );
    say!(
        "wrote {} (best: {})",
        report.out_dir.display(),
        report.out_dir.join("best/checkpoint.safetensors").display()
    );
    Ok(())
}

/// Runs (or resumes) the protocol with progress on stderr.
pub(crate) fn run_protocol(opts: &RunOptions) -> Result<sasra_protocol::RunReport> {
    let reporter = Reporter::new();
    let report = sasra_protocol::run(opts, &|p| reporter.show(p))?;
    reporter.finish();
    Ok(report)
}

/// Progress on stderr, one bar per stage ([`super::progress::StageBars`]): a bar on a
/// terminal, otherwise a plain line every 10 s and at the end of each stage (so a job under
/// nohup or a scheduler shows where it is).
struct Reporter {
    bars: super::progress::StageBars<Stage>,
    abort_at: Option<(String, usize)>,
}

fn stage_name(s: Stage) -> String {
    match s {
        Stage::Collect { round: 0 } => "collect (teacher forcing)".into(),
        Stage::Collect { round } => format!("collect (DAgger round {round})"),
        Stage::Train { epoch, round: 0 } => format!("epoch {epoch} (teacher forcing)"),
        Stage::Train { epoch, round } => format!("epoch {epoch} (DAgger round {round})"),
        Stage::Validate { epoch } => format!("validate epoch {epoch}"),
        Stage::CollectVal => "collect (the expert on the validation episodes)".into(),
    }
}

/// `collect0`, `train3`, `validate3`: the names the test hook `SASRA_TEST_ABORT_AT` uses.
fn stage_key(s: Stage) -> String {
    match s {
        Stage::Collect { round } => format!("collect{round}"),
        Stage::Train { epoch, .. } => format!("train{epoch}"),
        Stage::Validate { epoch } => format!("validate{epoch}"),
        Stage::CollectVal => "collectval".into(),
    }
}

impl Reporter {
    fn new() -> Reporter {
        // Test hook: `SASRA_TEST_ABORT_AT=train1:3` aborts when epoch 1 reports its third
        // iteration.
        Reporter {
            bars: super::progress::StageBars::new(),
            abort_at: super::progress::abort_hook(),
        }
    }

    fn show(&self, p: sasra_protocol::Progress) {
        super::progress::abort_if(&self.abort_at, &stage_key(p.stage), p.done);
        let unit = match p.stage {
            Stage::Train { .. } => "iterations",
            _ => "episodes",
        };
        let name = stage_name(p.stage);
        let note = match p.loss {
            Some(loss) => format!("{name}, loss {loss:.4}"),
            None => name,
        };
        self.bars.show(p.stage, unit, note, p.done, p.total);
    }

    fn finish(&self) {
        self.bars.finish();
    }
}

fn fixed_iterations(a: &TrainArgs, model: ModelConfig) -> Result<()> {
    let (Some(split), Some(scenes), Some(iterations)) = (&a.split, &a.scenes, a.iterations) else {
        bail!("fixed-iteration mode needs --split, --scenes and --iterations");
    };
    if a.backbones.is_some() {
        bail!("--backbones is for the protocol (--bench); the fixed-iteration mode draws its own");
    }
    if iterations == 0 {
        bail!("--iterations 0: expected at least 1");
    }
    if !(a.lr.is_finite() && a.lr > 0.0) {
        bail!("--lr {}: expected a positive number", a.lr);
    }
    let opts = TrainOptions {
        split_file: super::eval::split_file(split)?,
        scenes_dir: scenes.clone(),
        out_dir: a.out.clone(),
        model,
        trainer: TrainerConfig {
            lr: a.lr,
            grad_clip_norm: (a.grad_clip > 0.0).then_some(a.grad_clip),
            adam_eps: a.adam_eps,
            shards: a.shards.unwrap_or_else(sasra_model::train::default_shards),
            ..TrainerConfig::default()
        },
        map: MapConfig::default(),
        env: EnvConfig::default(),
        episodes: a.episodes,
        iterations,
        batch_size: a.batch_size,
        seed: a.seed,
        word_embeddings: a.embeddings.clone(),
    };
    let progress = super::progress::Progress::new("steps");
    let report = train(&opts, &|p: Progress| {
        match p.loss {
            Some(loss) => progress.message(format!("train, loss {loss:.4}")),
            None => progress.message(p.stage.to_string()),
        }
        progress.update(p.done, p.total);
    })?;
    progress.finish();
    say!(
        "trained {} ({} trainable parameters) on {} episodes ({} steps) for {} iterations: loss {:.4} -> {:.4}",
        a.model,
        report.params,
        report.episodes,
        report.steps,
        report.iterations,
        report.first_loss,
        report.last_loss
    );
    say!("wrote {}", report.checkpoint.display());
    Ok(())
}

/// The resolved config of `--model`, `--ablation` and `--preset`.
pub fn model_config(
    model: &str,
    ablation: Option<&str>,
    preset: ModelPresetArg,
) -> Result<ModelConfig> {
    let kind = ModelKind::from_name(model)?;
    let ablation = ablation.map(Ablation::from_name).transpose()?;
    Ok(ModelConfig::preset(kind, ablation, model_preset(preset))?)
}

pub fn model_preset(p: ModelPresetArg) -> Preset {
    match p {
        ModelPresetArg::Tiny => Preset::Tiny,
        ModelPresetArg::Quick => Preset::Quick,
        ModelPresetArg::Paper => Preset::Paper,
    }
}
