//! `sasra reproduce --scale smoke`: the whole experiment end to end at the tiny presets,
//! killed once in its first training run and resumed, then re-run to the same bytes.

mod common;

use common::{sasra, sasra_fails, temp_dir};
use std::path::Path;
use std::process::Command;

const OUTPUTS: [&str; 9] = [
    "table1.md",
    "table2.md",
    "comparisons.md",
    "tables.csv",
    "comparisons.csv",
    "report.json",
    "curves/val_seen_spl.png",
    "curves/val_seen_ndtw.png",
    "curves/loss.png",
];

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()))
}

#[test]
fn the_smoke_scale_runs_end_to_end_resumes_after_a_kill_and_repeats_its_bytes() {
    let dir = temp_dir("reproduce-smoke");
    let out = dir.join("x");
    let out_s = out.to_string_lossy().to_string();
    let args = ["reproduce", "--scale", "smoke", "--out", &out_s];

    // Killed (abort, no clean-up) at the first iteration of the first training run.
    let killed = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .env("SASRA_TEST_ABORT_AT", "train0:1")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the abort hook did not fire");
    assert!(!out.join("table1.md").exists());
    assert!(
        out.join("eval/random/seed_0/val_seen/episodes.jsonl")
            .is_file(),
        "the blind agents' evaluations come before the first training run"
    );

    // Some models only (the direction-aware control), resuming the killed directory: their
    // parts and the blind agents', no tables, and the models left named.
    let arms = |keys: &'static str| [&args[..], &["--arms", keys][..]].concat();
    let err = sasra_fails(&arms("sasra,nope"));
    assert!(
        err.contains("--arms: unknown model `nope`") && err.contains("sasra-dir"),
        "{err}"
    );
    let some = sasra(&arms("sasra-dir"));
    assert!(
        some.contains("the tables need sasra, seq2seq,") && some.contains("without --arms"),
        "{some}"
    );
    assert!(!out.join("table1.md").exists());
    assert!(out
        .join("eval/sasra-dir/tf/seed_0/val_unseen/stats.json")
        .is_file());
    assert!(!out.join("eval/seq2seq").exists());

    // The whole plan completes the directory.
    let stdout = sasra(&args);
    assert!(
        stdout.contains("# Table 1, smoke scale, pretrained encoders"),
        "{stdout}"
    );
    let first: Vec<Vec<u8>> = OUTPUTS.iter().map(|f| read(&out, f)).collect();

    // Every row of both tables, ours beside the paper's.
    let t1 = String::from_utf8(read(&out, "table1.md")).unwrap();
    for row in [
        "Random",
        "Forward-Only",
        "Seq2Seq",
        "Seq2Seq-SM",
        "CMA",
        "CMA-SM",
        "SASRA",
    ] {
        assert!(
            t1.contains(&format!("| {row} |")),
            "table 1 lacks {row}:\n{t1}"
        );
    }
    // Twelve rows of the paper's, and the direction-aware control, which it does not have.
    assert_eq!(t1.matches("| ours |").count(), 13, "{t1}");
    assert_eq!(t1.matches("| paper |").count(), 13, "{t1}");
    assert!(
        t1.contains("| SASRA, direction-aware map | ✓ |  | ours |")
            && t1.contains("| paper | not in the paper |"),
        "{t1}"
    );
    assert!(
        t1.contains("| 0.36 | 0.34 | 0.53 | 8.89 | 7.17 |"),
        "SASRA's DAgger row of the paper"
    );
    let t2 = String::from_utf8(read(&out, "table2.md")).unwrap();
    assert_eq!(t2.matches("| ours |").count(), 4, "{t2}");
    let report: serde_json::Value = serde_json::from_slice(&read(&out, "report.json")).unwrap();
    let claims = report["report"]["claims"].as_array().unwrap();
    assert!(claims.len() >= 20, "{} claims", claims.len());
    for c in claims {
        let d = &c["difference"];
        let (lo, mean, hi) = (
            d["lo"].as_f64().unwrap(),
            d["mean"].as_f64().unwrap(),
            d["hi"].as_f64().unwrap(),
        );
        assert!(lo <= mean && mean <= hi, "{c}");
        let v = c["interval_verdict"].as_str().unwrap();
        let want = if lo > 0.0 {
            "supports"
        } else if hi < 0.0 {
            "contradicts"
        } else {
            "cannot_tell"
        };
        assert_eq!(v, want, "{c}");
        // The verdict a tool reads is never a support earned against the blind agents' level.
        let blind = c["a_at_blind_level"] == true || c["b_at_blind_level"] == true;
        if blind {
            assert_eq!(c["verdict"], "blind_level", "{c}");
        } else if v == "cannot_tell" {
            assert_eq!(c["verdict"], "cannot_tell", "{c}");
        }
    }
    let controls = report["report"]["controls"].as_array().unwrap();
    assert!(
        controls
            .iter()
            .any(|c| c["b"].as_str().unwrap().contains("shuffled")),
        "the shuffled-instruction control is reported"
    );
    assert_eq!(
        controls
            .iter()
            .filter(|c| c["a"] == "sasra-dir/tf" && c["b"] == "sasra/tf")
            .count(),
        4,
        "the direction-aware map against the Gaussian, SR and SPL on both splits"
    );
    let dir_run: serde_json::Value =
        serde_json::from_slice(&read(&out.join("runs/sasra-dir/seed_0/tf"), "run.json")).unwrap();
    assert_eq!(dir_run["model"]["map_position"], "directional");
    // Every agent ran the 3 episodes of each evaluation split.
    for row in report["report"]["table1"].as_array().unwrap() {
        assert_eq!(row["val_seen"]["episodes"], 3, "{row}");
        assert_eq!(row["val_unseen"]["episodes"], 3, "{row}");
    }
    // Figure 4: at least one of a success and a failure was drawn.
    let fig = &report["figure4"];
    let drawn: Vec<String> = ["success", "failure"]
        .iter()
        .filter_map(|k| fig[k].as_u64().map(|id| format!("figure4/{k}_{id}")))
        .collect();
    assert!(!drawn.is_empty(), "{fig}");
    for d in &drawn {
        for f in [
            "overview.png",
            "episode.gif",
            "episode.json",
            "step_000.png",
        ] {
            assert!(out.join(d).join(f).is_file(), "{d}/{f}");
        }
    }
    // The encoders were pretrained first, and every model trained with them.
    let encoders = read(&out, "pretrain/backbones.safetensors");
    assert!(out.join("pretrain/results.json").is_file());
    for run in [
        "sasra/seed_0/tf",
        "seq2seq/seed_0/dagger",
        "sasra-no-sm/seed_0/tf",
    ] {
        assert!(
            read(&out.join("runs").join(run), "backbones.safetensors") == encoders,
            "{run} did not train with the pretrained encoders"
        );
    }
    // The runs are the protocol's own run directories.
    for run in [
        "sasra/seed_0/tf",
        "sasra/seed_0/dagger",
        "cma-sm/seed_0/dagger",
        "sasra-no-had/seed_0/tf",
    ] {
        assert!(
            out.join("runs")
                .join(run)
                .join("best/checkpoint.safetensors")
                .is_file(),
            "{run}"
        );
    }

    // A re-run finds everything done and writes the same bytes.
    sasra(&args);
    for (f, before) in OUTPUTS.iter().zip(&first) {
        assert!(read(&out, f) == *before, "{f} changed on a re-run");
    }

    // Moved to a new machine without its checkpoints: the collection (tools/) less one
    // evaluation of SASRA's DAgger run. The new directory takes every other part, trains only
    // SASRA again (its DAgger run is needed, and it starts from teacher forcing's checkpoint)
    // and ends with the same bytes.
    let collection = dir.join("collected");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/reproduce_collect.sh");
    let status = Command::new("bash")
        .arg(&script)
        .arg(&out)
        .arg(&collection)
        .status()
        .unwrap();
    assert!(status.success(), "{}", script.display());
    assert!(!collection
        .join("runs/sasra/seed_0/tf/best/checkpoint.safetensors")
        .exists());
    std::fs::remove_dir_all(collection.join("eval/sasra/dagger/seed_0/val_unseen")).unwrap();
    let moved = dir.join("moved");
    let moved_s = moved.to_string_lossy().to_string();
    let take = |out: &str, from: &Path| {
        let from = from.to_string_lossy().to_string();
        sasra(&[
            "reproduce",
            "--scale",
            "smoke",
            "--out",
            out,
            "--take",
            &from,
        ])
    };
    let stdout = take(&moved_s, &collection);
    assert!(
        stdout.contains("took 32 evaluations and 11 training runs"),
        "{stdout}"
    );
    for run in ["sasra/seed_0/tf", "sasra/seed_0/dagger"] {
        let best = moved
            .join("runs")
            .join(run)
            .join("best/checkpoint.safetensors");
        assert!(best.is_file(), "{run} was not trained again");
    }
    for run in ["seq2seq/seed_0/tf", "sasra-no-had/seed_0/tf"] {
        let run = moved.join("runs").join(run);
        assert!(run.join("results.json").is_file(), "{}", run.display());
        assert!(
            !run.join("best").exists(),
            "{} was trained again",
            run.display()
        );
    }
    for (f, before) in OUTPUTS.iter().zip(&first) {
        assert!(read(&moved, f) == *before, "{f} differs when taken");
    }
    // A collection of another scale, or with other episodes, is refused, naming what differs.
    let mut identity: serde_json::Value =
        serde_json::from_slice(&read(&collection, "reproduce.json")).unwrap();
    identity["scale"] = serde_json::json!("small");
    std::fs::write(collection.join("reproduce.json"), identity.to_string()).unwrap();
    let err = sasra_fails(&[
        "reproduce",
        "--scale",
        "smoke",
        "--out",
        &dir.join("z").to_string_lossy(),
        "--take",
        &collection.to_string_lossy(),
    ]);
    assert!(
        err.contains("reproduce.json is \"small\" (field `scale`)"),
        "{err}"
    );

    // Another scale in the same directory is refused, naming the field.
    let err = sasra_fails(&["reproduce", "--scale", "small", "--out", &out_s]);
    assert!(
        err.contains("field `scale`") && err.contains("another --out"),
        "{err}"
    );
    let err = sasra_fails(&[
        "reproduce",
        "--scale",
        "smoke",
        "--encoders",
        "random",
        "--out",
        &out_s,
    ]);
    assert!(err.contains("field `encoders`"), "{err}");

    // A benchmark of another seed where the scale's belongs is refused, naming the field.
    let other = dir.join("y");
    std::fs::create_dir_all(other.join("bench")).unwrap();
    std::fs::copy(out.join("reproduce.json"), other.join("reproduce.json")).unwrap();
    let mut bench: serde_json::Value =
        serde_json::from_slice(&read(&out, "bench/benchmark.json")).unwrap();
    bench["seed"] = serde_json::json!(5);
    std::fs::write(other.join("bench/benchmark.json"), bench.to_string()).unwrap();
    let err = sasra_fails(&[
        "reproduce",
        "--scale",
        "smoke",
        "--out",
        &other.to_string_lossy(),
    ]);
    assert!(err.contains("benchmark.json: field `seed` is 5"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
