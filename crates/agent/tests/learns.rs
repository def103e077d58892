//! The done-when, end to end in the world: SASRA trained by teacher forcing on two
//! tiny-benchmark episodes reaches their goals when `evaluate` steps it; an untrained
//! checkpoint runs the same way and fails them.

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
    };
    evaluate(&opts, &|_, _| {}).unwrap()
}

#[test]
fn sasra_trained_on_two_episodes_reaches_their_goals_and_an_untrained_one_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let (split, scenes) = two_episode_split(dir.path());
    let model = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).unwrap();

    let untrained = dir.path().join("untrained");
    let fresh = model.init(&backend::cpu(), 5).unwrap();
    let ckpt = save_checkpoint(&untrained, &fresh, &model).unwrap();
    Backbones::new(&model, &backend::cpu(), 5)
        .unwrap()
        .save(&untrained.join(BACKBONES_FILE))
        .unwrap();
    let before = eval(&ckpt, &split, &scenes, &dir.path().join("eval-untrained"));
    assert_eq!(before.num_episodes, 2);
    assert_eq!(before.mean.success, 0.0, "untrained: {before:?}");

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
        iterations: 100,
        batch_size: 2,
        seed: 0,
        word_embeddings: None,
    };
    let report = train(&opts, &|_| {}).unwrap();
    assert_eq!(report.episodes, 2);
    assert!(
        report.last_loss < 0.05 * report.first_loss,
        "loss {} -> {}",
        report.first_loss,
        report.last_loss
    );
    let after = eval(
        &report.checkpoint,
        &split,
        &scenes,
        &dir.path().join("eval-trained"),
    );
    assert_eq!(after.mean.success, 1.0, "trained: {after:?}");
}
