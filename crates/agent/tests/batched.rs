//! An untrained tiny SASRA evaluated with many episodes side by side (`evaluate_batched`): at
//! batch 1 it gives the per-episode path's results line for line, at batch 3 sane ones; the
//! bytes do not depend on the thread count, and a killed run resumes to the same bytes.

use sasra_agent::LearnedAgent;
use sasra_data::{read_dataset, read_ground_truth, write_dataset, write_ground_truth};
use sasra_env::EnvConfig;
use sasra_episodes::{generate_benchmark, Preset as BenchPreset};
use sasra_eval::{
    evaluate, evaluate_batched, EvalOptions, CONFIG_FILE, EPISODES_FILE, PARTIAL_FILE,
    PREDICTIONS_FILE, STATS_FILE,
};
use sasra_map::MapConfig;
use sasra_metrics::{Aggregate, MetricsConfig};
use sasra_model::{backend, Backbones, ModelConfig, ModelKind, Preset};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Episodes in the test split: batch 3 makes waves of 3, 3 and 1.
const EPISODES: usize = 7;
/// The action cap, low so that the untrained agent's walks stay short.
const MAX_STEPS: usize = 30;
const FINALS: [&str; 3] = [STATS_FILE, EPISODES_FILE, PREDICTIONS_FILE];

/// The tiny benchmark's first val_unseen episodes as a split of their own.
fn split(dir: &Path) -> (PathBuf, PathBuf) {
    generate_benchmark(&BenchPreset::Tiny.config(), 0, dir, &|_, _, _| {}).unwrap();
    let mut dataset = read_dataset(&dir.join("val_unseen/val_unseen.json.gz")).unwrap();
    let gt = read_ground_truth(&dir.join("val_unseen/val_unseen_gt.json.gz")).unwrap();
    dataset.episodes.truncate(EPISODES);
    let kept = dataset
        .episodes
        .iter()
        .map(|e| (e.episode_id, gt[&e.episode_id].clone()))
        .collect();
    let split = dir.join("seven/seven.json.gz");
    std::fs::create_dir_all(split.parent().unwrap()).unwrap();
    write_dataset(&dataset, &split).unwrap();
    write_ground_truth(&kept, &dir.join("seven/seven_gt.json.gz")).unwrap();
    (split, dir.join("scenes"))
}

/// Seeds the untrained model and its backbones: under it the agent STOPs after one or two
/// steps (most seeds walk to the cap or STOP at once everywhere), so waves shrink, their
/// middle slot first in the second wave.
const MODEL_SEED: u64 = 5;
/// A seed under which the agent walks to the cap in every episode.
const WALKING_SEED: u64 = 0;

/// An untrained tiny SASRA, with random backbones.
fn untrained(seed: u64) -> Arc<LearnedAgent> {
    let cfg = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).unwrap();
    let model = cfg.init(&backend::cpu(), seed).unwrap();
    let backbones = Backbones::new(&cfg, &backend::cpu(), seed).unwrap();
    let source = serde_json::json!({ "untrained": seed });
    let env = EnvConfig::default();
    Arc::new(LearnedAgent::new(model, backbones, &MapConfig::default(), &env, source).unwrap())
}

fn options(agent: &Arc<LearnedAgent>, split: &Path, scenes: &Path, out: &Path) -> EvalOptions {
    EvalOptions {
        split_file: split.to_path_buf(),
        gt_file: None,
        scenes_dir: scenes.to_path_buf(),
        env: EnvConfig {
            max_steps: MAX_STEPS,
            ..agent.env_config().clone()
        },
        agent: agent.clone(),
        seed: 0,
        out_dir: out.to_path_buf(),
        metrics: MetricsConfig::default(),
        render_all: false,
        shard: None,
    }
}

fn batched(
    opts: &EvalOptions,
    agent: &Arc<LearnedAgent>,
    batch: usize,
    threads: usize,
) -> Aggregate {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| evaluate_batched(opts, agent.clone(), batch, &|_, _| {}))
        .unwrap()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn finals(out: &Path) -> Vec<Vec<u8>> {
    FINALS.iter().map(|f| read(&out.join(f))).collect()
}

fn steps_taken(out: &Path) -> Vec<u64> {
    String::from_utf8(read(&out.join(EPISODES_FILE)))
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["steps_taken"].as_f64().unwrap() as u64
        })
        .collect()
}

fn assert_sane(stats: &Aggregate) {
    assert_eq!(stats.num_episodes, EPISODES, "{stats:?}");
    assert!((0.0..=1.0).contains(&stats.mean.success), "{stats:?}");
    assert!((0.0..=1.0).contains(&stats.mean.spl), "{stats:?}");
    assert!((0.0..=1.0).contains(&stats.mean.ndtw), "{stats:?}");
    assert!(stats.mean.distance_to_goal.is_finite() && stats.mean.distance_to_goal >= 0.0);
    assert!(stats.mean.steps_taken >= 1.0 && stats.mean.steps_taken <= MAX_STEPS as f64);
}

#[test]
fn batched_evaluation_matches_the_per_episode_path_and_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let (split, scenes) = split(dir.path());
    let agent = untrained(MODEL_SEED);
    let out = |name: &str| dir.path().join(name);

    // Batch 1 steps exactly as the per-episode policy does: the same lines.
    let single = options(&agent, &split, &scenes, &out("per-episode"));
    let per_episode = evaluate(&single, &|_, _| {}).unwrap();
    let one = options(&agent, &split, &scenes, &out("batch-1"));
    assert_eq!(batched(&one, &agent, 1, 2), per_episode);
    assert_eq!(finals(&one.out_dir), finals(&single.out_dir));

    // Batch 3: sane results; episodes that STOP early leave their wave while others walk on.
    let three = options(&agent, &split, &scenes, &out("batch-3"));
    let stats = batched(&three, &agent, 3, 2);
    assert_sane(&stats);
    let steps = steps_taken(&three.out_dir);
    assert!(
        steps.chunks(3).any(|w| w.iter().any(|&s| s != w[0])),
        "no wave shrank (steps {steps:?}); pick another model seed"
    );
    let config: serde_json::Value =
        serde_json::from_slice(&read(&three.out_dir.join(CONFIG_FILE))).unwrap();
    assert_eq!(config["agent"]["batch"], 3, "{config}");

    // The same bytes on one rayon thread, for short episodes and for walks to the cap.
    let one_thread = options(&agent, &split, &scenes, &out("batch-3-one-thread"));
    batched(&one_thread, &agent, 3, 1);
    assert_eq!(finals(&one_thread.out_dir), finals(&three.out_dir));
    let walker = untrained(WALKING_SEED);
    let walks: Vec<EvalOptions> = ["walks-1", "walks-2"]
        .iter()
        .map(|name| options(&walker, &split, &scenes, &out(name)))
        .collect();
    assert_sane(&batched(&walks[0], &walker, 3, 1));
    batched(&walks[1], &walker, 3, 2);
    assert_eq!(finals(&walks[0].out_dir), finals(&walks[1].out_dir));
    assert_eq!(
        steps_taken(&walks[0].out_dir),
        vec![MAX_STEPS as u64; EPISODES]
    );

    // A kill after two whole journal lines, in the middle of the third: the rerun keeps the
    // two, reruns the waves they left unfinished whole, and ends with the same bytes.
    let killed = options(&agent, &split, &scenes, &out("killed"));
    batched(&killed, &agent, 3, 2);
    let partial = killed.out_dir.join(PARTIAL_FILE);
    let text = read(&partial);
    let lines: Vec<&[u8]> = text.split_inclusive(|&b| b == b'\n').collect();
    assert_eq!(lines.len(), EPISODES);
    let mut cut: Vec<u8> = lines[..2].concat();
    cut.extend_from_slice(&lines[2][..lines[2].len() / 2]);
    std::fs::write(&partial, &cut).unwrap();
    for f in FINALS {
        std::fs::remove_file(killed.out_dir.join(f)).unwrap();
    }
    let seen = std::sync::Mutex::new(Vec::new());
    let progress = |done: usize, _: usize| seen.lock().unwrap().push(done);
    evaluate_batched(&killed, agent.clone(), 3, &progress).unwrap();
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.first(), Some(&2), "two episodes were kept: {seen:?}");
    assert_eq!(seen.last(), Some(&EPISODES), "{seen:?}");
    assert_eq!(finals(&killed.out_dir), finals(&three.out_dir));
    assert_eq!(read(&partial).split(|&b| b == b'\n').count(), EPISODES + 1);

    // Another batch size is another run: its journal is not resumed.
    let err = evaluate_batched(&killed, agent.clone(), 2, &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("\"batch\":3") && err.contains("\"batch\":2"),
        "{err}"
    );
}
