//! `sasra pretrain`: the encoders of a preset trained on the simulator's free targets.

use crate::args::PretrainArgs;
use anyhow::Result;
use sasra_env::EnvConfig;
use sasra_model::{ModelConfig, ModelKind};
use sasra_pretrain::{pretrain, PretrainOptions, Progress, Stage};
use std::sync::Mutex;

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
    // Test hook: `SASRA_TEST_ABORT_AT=pretrain1:2` aborts the process (as kill -9 would) when
    // epoch 1 reports its second batch.
    let abort_at: Option<(usize, usize)> =
        std::env::var("SASRA_TEST_ABORT_AT").ok().and_then(|v| {
            let (stage, n) = v.split_once(':')?;
            Some((
                stage.strip_prefix("pretrain")?.parse().ok()?,
                n.parse().ok()?,
            ))
        });
    let current: Mutex<Option<(Stage, super::progress::Progress)>> = Mutex::new(None);
    let report = pretrain(opts, &|p: Progress| {
        if let (Some((epoch, n)), Stage::Epoch(e)) = (abort_at, p.stage) {
            if e == epoch && p.done == n {
                eprintln!("SASRA_TEST_ABORT_AT=pretrain{epoch}:{n}: aborting");
                std::process::abort();
            }
        }
        let mut cur = current.lock().unwrap_or_else(|e| e.into_inner());
        if cur.as_ref().map(|(s, _)| *s) != Some(p.stage) {
            if let Some((_, old)) = cur.take() {
                old.finish();
            }
            let unit = if matches!(p.stage, Stage::Epoch(_)) {
                "batches"
            } else {
                "frames"
            };
            *cur = Some((p.stage, super::progress::Progress::new(unit)));
        }
        if let Some((_, bar)) = cur.as_ref() {
            let name = match p.stage {
                Stage::RenderTrain => "render train frames".to_owned(),
                Stage::RenderVal => "render val_unseen frames".to_owned(),
                Stage::Epoch(e) => format!("epoch {e}"),
                Stage::Evaluate => "evaluate".to_owned(),
            };
            bar.message(match p.loss {
                Some(l) => format!("{name}, loss {l:.4}"),
                None => name,
            });
            bar.update(p.done, p.total);
        }
    })?;
    if let Some((_, bar)) = current.lock().unwrap_or_else(|e| e.into_inner()).take() {
        bar.finish();
    }
    Ok(report)
}
