//! `evaluate_batched` with per-episode agents as a batch ([`PolicyBatch`]): the same episodes
//! as `evaluate`, bytes that do not depend on threads, a killed run resumed mid-wave to the same
//! bytes, and the batch size in the run's identity.

mod common;

use common::{fixture, no_progress, read};
use sasra_eval::{
    evaluate, evaluate_batched, AgentKind, EvalOptions, PolicyBatch, CONFIG_FILE, EPISODES_FILE,
    PARTIAL_FILE, PREDICTIONS_FILE, STATS_FILE,
};
use std::sync::Arc;

const FINALS: [&str; 3] = [STATS_FILE, EPISODES_FILE, PREDICTIONS_FILE];

fn finals(opts: &EvalOptions) -> Vec<Vec<u8>> {
    FINALS.iter().map(|f| read(&opts.out_dir.join(f))).collect()
}

fn random() -> Arc<PolicyBatch> {
    Arc::new(PolicyBatch(Arc::new(AgentKind::Random)))
}

fn on_threads(threads: usize, opts: &EvalOptions, batch: usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| evaluate_batched(opts, random(), batch, &no_progress))
        .unwrap();
}

#[test]
fn batches_of_per_episode_agents_give_the_per_episode_results() {
    let fx = fixture(2, 3);
    let alone = fx.options(AgentKind::Random, 5, "alone");
    evaluate(&alone, &no_progress).unwrap();
    for batch in [1, 4, 10] {
        let opts = fx.options(AgentKind::Random, 5, &format!("batch-{batch}"));
        on_threads(2, &opts, batch);
        assert_eq!(finals(&opts), finals(&alone), "batch {batch}");
        let config: serde_json::Value =
            serde_json::from_slice(&read(&opts.out_dir.join(CONFIG_FILE))).unwrap();
        assert_eq!(
            config["agent"],
            serde_json::json!({"agent": "random", "batch": batch})
        );
    }
}

#[test]
fn batched_bytes_do_not_depend_on_threads_and_a_killed_run_resumes_to_them() {
    let fx = fixture(2, 3);
    let one = fx.options(AgentKind::Random, 3, "one");
    let two = fx.options(AgentKind::Random, 3, "two");
    on_threads(1, &one, 4);
    on_threads(2, &two, 4);
    assert_eq!(finals(&one), finals(&two));

    let partial = two.out_dir.join(PARTIAL_FILE);
    let text = read(&partial);
    let lines: Vec<&[u8]> = text.split_inclusive(|&b| b == b'\n').collect();
    assert_eq!(lines.len(), fx.episodes.len());
    let mut cut: Vec<u8> = lines[..1].concat();
    cut.extend_from_slice(&lines[1][..lines[1].len() / 3]);
    std::fs::write(&partial, &cut).unwrap();
    for f in FINALS {
        std::fs::remove_file(two.out_dir.join(f)).unwrap();
    }
    let seen = std::sync::Mutex::new(Vec::new());
    let progress = |done: usize, _: usize| seen.lock().unwrap().push(done);
    evaluate_batched(&two, random(), 4, &progress).unwrap();
    assert_eq!(seen.lock().unwrap()[0], 1, "one episode was kept");
    assert_eq!(finals(&two), finals(&one));
    let journal = String::from_utf8(read(&partial)).unwrap();
    assert_eq!(journal.lines().count(), fx.episodes.len());

    let err = evaluate_batched(&two, random(), 2, &no_progress)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("\"batch\":4") && err.contains("\"batch\":2"),
        "{err}"
    );
}

#[test]
fn a_batch_of_none_is_refused() {
    let fx = fixture(1, 1);
    let opts = fx.options(AgentKind::Oracle, 0, "out");
    let err = evaluate_batched(&opts, random(), 0, &no_progress).unwrap_err();
    assert!(err.to_string().contains("batch size 0"), "{err}");
}
