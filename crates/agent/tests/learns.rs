//! Memorisation in the world: each learned model (SASRA and the four baselines), trained by
//! teacher forcing on two tiny-benchmark episodes, reaches their goals and stops there when
//! `evaluate` steps it; an untrained checkpoint runs the same way and fails them. A model that
//! cannot learn to take STOP where its expert does (the baselines at the small scale walked
//! to the step cap) fails here.
//!
//! The baselines are tested at the quick preset, the size the medium scale trains them at
//! (Seq2Seq-SM at tiny, where it fits as well and runs faster):
//! at the tiny one (an 8-wide instruction state, 8-wide depth, 16-wide RGB, a 32-wide GRU)
//! Seq2Seq without the previous action cannot fit the two episodes (loss 1.31 -> 0.37 in 300
//! iterations, measured 2026-12-22), and with it fits the loss (0.31) but walks on past the
//! goal (114 steps for 36): it copies its previous action instead of stopping.

use sasra_agent::{train, LearnedAgent, TrainOptions, BACKBONES_FILE};
use sasra_data::{read_dataset, read_ground_truth, write_dataset, write_ground_truth};
use sasra_env::EnvConfig;
use sasra_episodes::{generate_benchmark, Preset as BenchPreset};
use sasra_eval::{evaluate, EvalOptions};
use sasra_map::MapConfig;
use sasra_metrics::MetricsConfig;
use sasra_model::{
    backend, save_checkpoint, Backbones, ModelConfig, ModelKind, Preset, TrainerConfig,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The tiny benchmark and a split of its two shortest train episodes.
fn two_episode_split(dir: &Path) -> (PathBuf, PathBuf) {
    generate_benchmark(&BenchPreset::Tiny.config(), 0, dir, &|_, _, _| {}).unwrap();
    let train = dir.join("train/train.json.gz");
    let mut dataset = read_dataset(&train).unwrap();
    let gt = read_ground_truth(&dir.join("train/train_gt.json.gz")).unwrap();
    dataset
        .episodes
        .sort_by_key(|e| (gt[&e.episode_id].actions.len(), e.episode_id));
    dataset.episodes.truncate(2);
    let kept = dataset
        .episodes
        .iter()
        .map(|e| (e.episode_id, gt[&e.episode_id].clone()))
        .collect();
    let split = dir.join("two/two.json.gz");
    std::fs::create_dir_all(split.parent().unwrap()).unwrap();
    write_dataset(&dataset, &split).unwrap();
    write_ground_truth(&kept, &dir.join("two/two_gt.json.gz")).unwrap();
    (split, dir.join("scenes"))
}

fn eval(checkpoint: &Path, split: &Path, scenes: &Path, out: &Path) -> sasra_metrics::Aggregate {
    let agent = LearnedAgent::load(checkpoint, &EnvConfig::default()).unwrap();
    let opts = EvalOptions {
        split_file: split.to_path_buf(),
        gt_file: None,
        scenes_dir: scenes.to_path_buf(),
        env: agent.env_config().clone(),
        agent: Arc::new(agent),
        seed: 0,
        out_dir: out.to_path_buf(),
        metrics: MetricsConfig::default(),
        render_all: false,
        shard: None,
    };
    evaluate(&opts, &|_, _| {}).unwrap()
}

/// Trains `kind` at `preset` (VLN-CE's optimizer: Adam, eps 1e-8, no clipping; LR 3e-3) for
/// `iterations` on the two episodes and evaluates it on them; with `untrained_too`, first
/// checks that the same model untrained fails them (once is enough to show the episodes are
/// not solved by chance: an untrained model walks to the cap, which is the slow part).
fn memorise(kind: ModelKind, preset: Preset, iterations: usize, untrained_too: bool) {
    let dir = tempfile::tempdir().unwrap();
    let (split, scenes) = two_episode_split(dir.path());
    let model = ModelConfig::preset(kind, None, preset).unwrap();

    if untrained_too {
        let untrained = dir.path().join("untrained");
        let fresh = model.init(&backend::cpu(), 5).unwrap();
        let ckpt = save_checkpoint(&untrained, &fresh, &model).unwrap();
        Backbones::new(&model, &backend::cpu(), 5)
            .unwrap()
            .save(&untrained.join(BACKBONES_FILE))
            .unwrap();
        let before = eval(&ckpt, &split, &scenes, &dir.path().join("eval-untrained"));
        assert_eq!(before.num_episodes, 2);
        assert_eq!(before.mean.success, 0.0, "{kind:?} untrained: {before:?}");
    }

    let opts = TrainOptions {
        split_file: split.clone(),
        scenes_dir: scenes.clone(),
        out_dir: dir.path().join("trained"),
        model,
        trainer: TrainerConfig {
            lr: 3e-3,
            ..TrainerConfig::default()
        },
        map: MapConfig::default(),
        env: EnvConfig::default(),
        episodes: None,
        iterations,
        batch_size: 2,
        seed: 0,
        word_embeddings: None,
    };
    let report = train(&opts, &|_| {}).unwrap();
    assert_eq!(report.episodes, 2);
    assert!(
        report.last_loss < 0.05 * report.first_loss,
        "{kind:?} loss {} -> {}",
        report.first_loss,
        report.last_loss
    );
    let after = eval(
        &report.checkpoint,
        &split,
        &scenes,
        &dir.path().join("eval-trained"),
    );
    assert_eq!(after.mean.success, 1.0, "{kind:?} trained: {after:?}");
}

#[test]
fn sasra_trained_on_two_episodes_reaches_their_goals_and_an_untrained_one_does_not() {
    memorise(ModelKind::Sasra, Preset::Tiny, 100, true);
}

#[test]
fn seq2seq_memorises_two_episodes() {
    // Without the previous action (VLN-CE's default) Seq2Seq needs more iterations than
    // the others: 100 leave its loss at 0.56 and it stops a step short.
    memorise(ModelKind::Seq2Seq, Preset::Quick, 300, false);
}

#[test]
fn cma_memorises_two_episodes() {
    memorise(ModelKind::Cma, Preset::Quick, 100, false);
}

#[test]
fn seq2seq_sm_memorises_two_episodes() {
    // At tiny: the map's 400 tokens make the quick preset slow in the test profile, and
    // with the map Seq2Seq fits two episodes at tiny too (measured: 1.43 -> 0.008 in 300).
    memorise(ModelKind::Seq2SeqSm, Preset::Tiny, 300, false);
}

#[test]
fn cma_sm_memorises_two_episodes() {
    memorise(ModelKind::CmaSm, Preset::Quick, 100, false);
}
