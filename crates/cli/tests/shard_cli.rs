//! `sasra eval --shard K/N` and `sasra eval merge` as a cluster runs them: the parts as
//! separate processes side by side (a job array), then one merge whose files equal an
//! unsharded run's, byte for byte; parts that do not make one evaluation are refused by name.

mod common;

use common::{sasra, sasra_fails, temp_dir, tiny_bench, train_tiny};
use std::process::Command;

const FILES: [&str; 4] = [
    "stats.json",
    "episodes.jsonl",
    "predictions.json",
    "eval_config.json",
];

#[test]
fn three_parts_run_as_processes_merge_to_one_runs_bytes() {
    let dir = temp_dir("shard");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 2);
    train_tiny(&dir.join("bench"), "seq2seq", &dir.join("run"), &[], &[]);
    let ckpt = d("run/checkpoint.safetensors");
    let eval_args = |out: &str| -> Vec<String> {
        [
            "eval",
            "--agent",
            "seq2seq",
            "--checkpoint",
            &ckpt,
            "--split",
            &d("bench/val_unseen"),
            "--scenes",
            &d("bench/scenes"),
            "--batch",
            "4",
            "--out",
            &d(out),
        ]
        .map(str::to_owned)
        .to_vec()
    };
    let whole = eval_args("whole");
    sasra(&whole.iter().map(String::as_str).collect::<Vec<_>>());

    // The three parts at once, as an array job's tasks would run.
    let children: Vec<_> = (0..3)
        .map(|k| {
            let mut args = eval_args(&format!("part-{k}"));
            args.extend(["--shard".to_owned(), format!("{k}/3")]);
            Command::new(env!("CARGO_BIN_EXE_sasra"))
                .args(&args)
                .output()
                .unwrap()
        })
        .collect();
    for (k, out) in children.iter().enumerate() {
        assert!(
            out.status.success(),
            "part {k}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let said = String::from_utf8_lossy(&out.stdout);
        assert!(said.contains(&format!("part {k}/3")), "{said}");
    }
    let merged = sasra(&[
        "eval",
        "merge",
        &d("part-2"),
        &d("part-0"),
        &d("part-1"),
        "--out",
        &d("merged"),
    ]);
    assert!(merged.contains("wrote"), "{merged}");
    for f in FILES {
        assert_eq!(
            std::fs::read(dir.join("merged").join(f)).unwrap(),
            std::fs::read(dir.join("whole").join(f)).unwrap(),
            "{f}"
        );
    }

    // A part of another evaluation (the random agent) is named.
    sasra(&[
        "eval",
        "--agent",
        "random",
        "--split",
        &d("bench/val_unseen"),
        "--scenes",
        &d("bench/scenes"),
        "--out",
        &d("random-1"),
        "--shard",
        "1/3",
    ]);
    let err = sasra_fails(&[
        "eval",
        "merge",
        &d("part-0"),
        &d("random-1"),
        &d("part-2"),
        "--out",
        &d("bad"),
    ]);
    assert!(
        err.contains("random-1") && err.contains("another evaluation"),
        "{err}"
    );
    let err = sasra_fails(&[
        "eval",
        "merge",
        &d("part-0"),
        &d("part-2"),
        "--out",
        &d("bad"),
    ]);
    assert!(err.contains("part 1/3 is missing"), "{err}");
    let err = sasra_fails(&[
        "eval",
        "--agent",
        "random",
        "--split",
        &d("bench/val_unseen"),
        "--scenes",
        &d("bench/scenes"),
        "--out",
        &d("x"),
        "--shard",
        "3/3",
    ]);
    assert!(err.contains("expected K/N"), "{err}");
}
