//! A killed evaluation resumes from its journal and ends with the same bytes as one that ran
//! through; the bytes do not depend on the thread count; other options are refused.

mod common;

use common::{fixture, no_progress, read};
use sasra_eval::{
    evaluate, AgentKind, EvalOptions, EPISODES_FILE, PARTIAL_FILE, PREDICTIONS_FILE, STATS_FILE,
};

const FINALS: [&str; 3] = [STATS_FILE, EPISODES_FILE, PREDICTIONS_FILE];

fn finals(opts: &EvalOptions) -> Vec<Vec<u8>> {
    FINALS.iter().map(|f| read(&opts.out_dir.join(f))).collect()
}

fn on_threads(threads: usize, opts: &EvalOptions) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| evaluate(opts, &no_progress)).unwrap();
}

#[test]
fn killed_run_resumes_to_the_same_bytes() {
    let fx = fixture(2, 3);
    let whole = fx.options(AgentKind::Random, 11, "whole");
    on_threads(2, &whole);
    let expected = finals(&whole);

    let killed = fx.options(AgentKind::Random, 11, "killed");
    on_threads(2, &killed);
    let partial = killed.out_dir.join(PARTIAL_FILE);
    let text = read(&partial);
    let lines: Vec<&[u8]> = text.split_inclusive(|&b| b == b'\n').collect();
    assert_eq!(lines.len(), fx.episodes.len());
    // A kill after two whole lines, in the middle of writing the third.
    let mut cut: Vec<u8> = lines[..2].concat();
    cut.extend_from_slice(&lines[2][..lines[2].len() / 2]);
    std::fs::write(&partial, &cut).unwrap();
    for f in FINALS {
        std::fs::remove_file(killed.out_dir.join(f)).unwrap();
    }
    let seen = std::sync::Mutex::new(Vec::new());
    let progress = |done: usize, _total: usize| seen.lock().unwrap().push(done);
    evaluate(&killed, &progress).unwrap();
    assert_eq!(seen.lock().unwrap()[0], 2, "two episodes were kept");
    assert_eq!(finals(&killed), expected);
    let journal = String::from_utf8(read(&partial)).unwrap();
    assert_eq!(journal.lines().count(), fx.episodes.len());
}

#[test]
fn bytes_do_not_depend_on_threads() {
    let fx = fixture(2, 3);
    let one = fx.options(AgentKind::Random, 3, "one");
    let two = fx.options(AgentKind::Random, 3, "two");
    on_threads(1, &one);
    on_threads(2, &two);
    assert_eq!(finals(&one), finals(&two));
}

#[test]
fn resuming_with_other_options_is_refused() {
    let fx = fixture(1, 2);
    let first = fx.options(AgentKind::Random, 1, "out");
    evaluate(&first, &no_progress).unwrap();
    let other_seed = EvalOptions {
        seed: 2,
        ..first.clone()
    };
    let err = evaluate(&other_seed, &no_progress).unwrap_err().to_string();
    assert!(err.contains("seed 1") && err.contains("seed 2"), "{err}");
    let other_agent = EvalOptions {
        agent: std::sync::Arc::new(AgentKind::Forward),
        ..first.clone()
    };
    assert!(evaluate(&other_agent, &no_progress).is_err());
    // The same options again: nothing to run, the same files.
    let before = finals(&first);
    evaluate(&first, &no_progress).unwrap();
    assert_eq!(finals(&first), before);
}

#[test]
fn a_damaged_journal_is_a_clear_error_not_a_silent_rerun() {
    let fx = fixture(1, 3);
    let opts = fx.options(AgentKind::Oracle, 0, "out");
    evaluate(&opts, &no_progress).unwrap();
    let partial = opts.out_dir.join(PARTIAL_FILE);
    let text = String::from_utf8(read(&partial)).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[1] = "{not json";
    std::fs::write(&partial, lines.join("\n") + "\n").unwrap();
    let err = evaluate(&opts, &no_progress).unwrap_err().to_string();
    assert!(
        err.contains(PARTIAL_FILE) && err.contains("line 2"),
        "{err}"
    );

    // A journal whose options were never recorded is not trusted either.
    std::fs::write(&partial, text).unwrap();
    std::fs::remove_file(opts.out_dir.join(sasra_eval::CONFIG_FILE)).unwrap();
    let err = evaluate(&opts, &no_progress).unwrap_err().to_string();
    assert!(err.contains("eval_config.json"), "{err}");
}

/// A split rewritten at the same path (regenerated with another seed, say) is another split:
/// its old results are not resumed, and the error says the file changed.
#[test]
fn a_split_rewritten_at_the_same_path_is_not_resumed() {
    let fx = fixture(1, 2);
    let opts = fx.options(AgentKind::Forward, 0, "out");
    evaluate(&opts, &no_progress).unwrap();
    let mut episodes = fx.episodes.clone();
    for e in &mut episodes {
        e.instruction.instruction_text = "walk to the goal again".into();
    }
    fx.write_split(episodes);
    let err = evaluate(&opts, &no_progress).unwrap_err().to_string();
    assert!(
        err.contains("split content") && err.contains("the file changed"),
        "{err}"
    );
}
