//! `sasra pretrain`: the encoders of a preset trained on the simulator's free targets.

use crate::args::PretrainArgs;
use anyhow::Result;
use sasra_env::EnvConfig;
use sasra_model::{ModelConfig, ModelKind};
use sasra_pretrain::{pretrain, PretrainOptions, Progress, Stage};

pub fn run(a: &PretrainArgs) -> Result<()> {
    let preset = super::train::model_preset(a.preset);
    let opts = PretrainOptions {
        bench_dir: a.bench.clone(),
        out_dir: a.out.clone(),
        model: ModelConfig::preset(ModelKind::Sasra, None, preset)?,
        env: EnvConfig::default(),
        frames: a.frames,
        val_frames: a.val_frames,
        epochs: a.epochs,
        batch_size: a.batch_size,
        lr: a.lr,
        seed: a.seed,
    };
    let report = run_pretrain(&opts)?;
    say!(
        "{} training frames from {} train houses, {} held-out frames from {} val_unseen houses",
        report.train_frames,
        report.train_houses,
        report.val_frames,
        report.val_unseen_houses
    );
    say!(
        "{:<22} {:>26} {:>26} {:>28}",
        "held out",
        "pretrained",
        "probe of random",
        "difference"
    );
    let f = |i: &sasra_experiments::Interval| format!("{:.3} [{:.3}, {:.3}]", i.mean, i.lo, i.hi);
    for (name, m) in &report.metrics {
        say!(
            "{:<22} {:>26} {:>26} {:>28}",
            name,
            f(&m.pretrained),
            f(&m.probe),
            format!(
                "{:+.3} [{:+.3}, {:+.3}]",
                m.difference.mean, m.difference.lo, m.difference.hi
            )
        );
    }
    say!(
        "wrote {} (the encoders; sasra train --backbones) and {}",
        a.out.join(sasra_pretrain::BACKBONES_FILE).display(),
        a.out.join("results.json").display()
    );
    Ok(())
}

/// Runs (or resumes) a pretraining run with progress on stderr.
pub(crate) fn run_pretrain(opts: &PretrainOptions) -> Result<sasra_pretrain::Report> {
    // Test hook: `SASRA_TEST_ABORT_AT=pretrain1:2` aborts when epoch 1 reports its second
    // batch.
    let abort_at = super::progress::abort_hook();
    let bars = super::progress::StageBars::new();
    let report = pretrain(opts, &|p: Progress| {
        if let Stage::Epoch(e) = p.stage {
            super::progress::abort_if(&abort_at, &format!("pretrain{e}"), p.done);
        }
        let (unit, name) = match p.stage {
            Stage::RenderTrain => ("frames", "render train frames".to_owned()),
            Stage::RenderVal => ("frames", "render val_unseen frames".to_owned()),
            Stage::Epoch(e) => ("batches", format!("epoch {e}")),
            Stage::Evaluate => ("frames", "evaluate".to_owned()),
        };
        let note = match p.loss {
            Some(l) => format!("{name}, loss {l:.4}"),
            None => name,
        };
        bars.show(p.stage, unit, note, p.done, p.total);
    })?;
    bars.finish();
    Ok(report)
}
