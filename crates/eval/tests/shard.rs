//! A split evaluated in parts (`Shard`) and merged: the unsharded run's bytes, for per-episode
//! and batched agents; a part killed and re-run resumes; parts that do not make one whole are
//! refused, naming the part.

mod common;

use common::{fixture, no_progress, read};
use sasra_eval::{
    evaluate, evaluate_batched, merge, AgentKind, EvalOptions, PolicyBatch, Shard, CONFIG_FILE,
    EPISODES_FILE, PARTIAL_FILE, PREDICTIONS_FILE, STATS_FILE,
};
use std::path::PathBuf;
use std::sync::Arc;

const FINALS: [&str; 4] = [STATS_FILE, EPISODES_FILE, PREDICTIONS_FILE, CONFIG_FILE];

fn same_files(a: &EvalOptions, b: &std::path::Path) {
    for f in FINALS {
        assert_eq!(read(&a.out_dir.join(f)), read(&b.join(f)), "{f}");
    }
}

fn part(opts: &EvalOptions, index: usize, count: usize) -> EvalOptions {
    EvalOptions {
        shard: Some(Shard { index, count }),
        out_dir: opts
            .out_dir
            .with_file_name(format!("part-{index}-of-{count}")),
        ..opts.clone()
    }
}

#[test]
fn parts_merge_to_the_unsharded_bytes() {
    let fx = fixture(2, 4);
    let whole = fx.options(AgentKind::Random, 7, "whole");
    evaluate(&whole, &no_progress).unwrap();
    let parts: Vec<EvalOptions> = (0..3).map(|k| part(&whole, k, 3)).collect();
    for p in &parts {
        evaluate(p, &no_progress).unwrap();
    }
    // Each part holds every third episode of the split.
    let held = std::fs::read_to_string(parts[1].out_dir.join(EPISODES_FILE)).unwrap();
    let ids: Vec<u64> = fx.episodes.iter().map(|e| e.episode_id).collect();
    assert_eq!(held.lines().count(), ids.iter().skip(1).step_by(3).count());
    let dirs: Vec<PathBuf> = parts.iter().rev().map(|p| p.out_dir.clone()).collect();
    let merged = fx.dir.path().join("merged");
    merge(&dirs, &merged).unwrap();
    same_files(&whole, &merged);
    // The merged directory is a finished unsharded run: resuming it changes nothing.
    let again = EvalOptions {
        out_dir: merged.clone(),
        ..whole.clone()
    };
    evaluate(&again, &no_progress).unwrap();
    same_files(&whole, &merged);
}

#[test]
fn batched_parts_keep_whole_waves_and_merge_to_the_batched_bytes() {
    let fx = fixture(2, 5);
    let agent = || Arc::new(PolicyBatch(Arc::new(AgentKind::Random)));
    let whole = fx.options(AgentKind::Random, 2, "whole");
    evaluate_batched(&whole, agent(), 3, &no_progress).unwrap();
    let parts: Vec<EvalOptions> = (0..2).map(|k| part(&whole, k, 2)).collect();
    for p in &parts {
        evaluate_batched(p, agent(), 3, &no_progress).unwrap();
    }
    // Waves of 3 in file order: part 0 holds waves 0 and 2 (episodes 0-2, 6-8).
    let text = std::fs::read_to_string(parts[0].out_dir.join(EPISODES_FILE)).unwrap();
    let held: Vec<u64> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["episode_id"]
                .as_u64()
                .unwrap()
        })
        .collect();
    let ids: Vec<u64> = fx.episodes.iter().map(|e| e.episode_id).collect();
    let mut want: Vec<u64> = [&ids[0..3], &ids[6..9]].concat();
    want.sort_unstable();
    assert_eq!(held, want);
    let merged = fx.dir.path().join("merged");
    merge(
        &[parts[0].out_dir.clone(), parts[1].out_dir.clone()],
        &merged,
    )
    .unwrap();
    same_files(&whole, &merged);
}

#[test]
fn a_killed_part_resumes_and_the_merge_waits_for_it() {
    let fx = fixture(2, 3);
    let whole = fx.options(AgentKind::Random, 1, "whole");
    evaluate(&whole, &no_progress).unwrap();
    let parts: Vec<EvalOptions> = (0..2).map(|k| part(&whole, k, 2)).collect();
    for p in &parts {
        evaluate(p, &no_progress).unwrap();
    }
    // Part 1 "killed": one finished line and half of the next, no final files.
    let journal = parts[1].out_dir.join(PARTIAL_FILE);
    let text = std::fs::read_to_string(&journal).unwrap();
    let first = text.lines().next().unwrap();
    std::fs::write(&journal, format!("{first}\n{}", &first[..first.len() / 2])).unwrap();
    for f in [STATS_FILE, EPISODES_FILE, PREDICTIONS_FILE] {
        std::fs::remove_file(parts[1].out_dir.join(f)).unwrap();
    }
    let dirs: Vec<PathBuf> = parts.iter().map(|p| p.out_dir.clone()).collect();
    let merged = fx.dir.path().join("merged");
    let err = merge(&dirs, &merged).unwrap_err().to_string();
    assert!(
        err.contains("part-1-of-2") && err.contains("has not finished"),
        "{err}"
    );
    evaluate(&parts[1], &no_progress).unwrap();
    merge(&dirs, &merged).unwrap();
    same_files(&whole, &merged);
}

#[test]
fn parts_that_are_not_one_whole_are_refused_by_name() {
    let fx = fixture(1, 4);
    let whole = fx.options(AgentKind::Random, 1, "whole");
    evaluate(&whole, &no_progress).unwrap();
    let run = |opts: EvalOptions| {
        evaluate(&opts, &no_progress).unwrap();
        opts.out_dir
    };
    let p0 = run(part(&whole, 0, 2));
    let p1 = run(part(&whole, 1, 2));
    let merged = fx.dir.path().join("merged");
    let refusal = |dirs: &[PathBuf]| merge(dirs, &merged).unwrap_err().to_string();

    let err = refusal(std::slice::from_ref(&p0));
    assert!(err.contains("part 1/2 is missing"), "{err}");
    let err = refusal(&[p0.clone(), p1.clone(), p1.clone()]);
    assert!(err.contains("is part 1/2 again"), "{err}");
    let err = refusal(&[p0.clone(), whole.out_dir.clone()]);
    assert!(
        err.contains("whole") && err.contains("not run with --shard"),
        "{err}"
    );

    let other_seed = EvalOptions {
        seed: 9,
        ..part(&whole, 1, 2)
    };
    let foreign = EvalOptions {
        out_dir: fx.dir.path().join("foreign"),
        ..other_seed
    };
    let foreign = run(foreign);
    let err = refusal(&[p0.clone(), foreign]);
    assert!(err.contains("foreign") && err.contains("seed 9"), "{err}");

    let thirds = EvalOptions {
        out_dir: fx.dir.path().join("third"),
        ..part(&whole, 1, 3)
    };
    let err = refusal(&[p0.clone(), run(thirds)]);
    assert!(err.contains("third"), "{err}");
    assert!(!merged.join(STATS_FILE).exists());
}

#[test]
fn shards_parse_as_k_of_n() {
    assert_eq!("0/1".parse::<Shard>(), Ok(Shard { index: 0, count: 1 }));
    for bad in ["1/1", "3", "a/2", "-1/2", "2/0", ""] {
        let err = bad.parse::<Shard>().unwrap_err();
        assert!(err.contains("expected K/N"), "{bad}: {err}");
    }
    assert!(Shard { index: 1, count: 3 }.holds(4));
    assert!(!Shard { index: 1, count: 3 }.holds(5));
}
