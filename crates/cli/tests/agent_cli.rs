//! `sasra train`, `sasra eval` with a learned agent and `sasra bench map|train|encoders`, through the
//! binary: a short run end to end, and the errors a user meets.

mod common;

use common::{refs, sasra, sasra_fails, temp_dir, tiny_bench, train_tiny};
use std::path::Path;

#[test]
fn train_then_eval_a_learned_agent_end_to_end() {
    let dir = temp_dir("agent-e2e");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 1);
    let train = |out_dir: &str, flags: &[&str], env: &[(&str, &str)]| {
        train_tiny(&dir.join("bench"), "cma", &dir.join(out_dir), flags, env)
    };
    let out = train("run", &[], &[]);
    // The same run on one rayon thread writes the same checkpoint, byte for byte.
    train("run-1-thread", &[], &[("RAYON_NUM_THREADS", "1")]);
    assert!(
        std::fs::read(dir.join("run/checkpoint.safetensors")).unwrap()
            == std::fs::read(dir.join("run-1-thread/checkpoint.safetensors")).unwrap(),
        "the checkpoint depends on the thread count"
    );
    assert!(
        out.contains("trained cma") && out.contains("on 2 episodes"),
        "{out}"
    );
    for f in [
        "checkpoint.safetensors",
        "config.json",
        "backbones.safetensors",
        "train_log.jsonl",
    ] {
        assert!(dir.join("run").join(f).is_file(), "{f} missing");
    }
    let log = std::fs::read_to_string(dir.join("run/train_log.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 2, "{log}");
    // Off by default, the progress monitor is not in config.json; on, it is, and the expert's
    // walks carry its targets.
    let config = std::fs::read_to_string(dir.join("run/config.json")).unwrap();
    assert!(!config.contains("progress_monitor"), "{config}");
    train("run-pm", &["--progress-monitor"], &[]);
    let config = std::fs::read_to_string(dir.join("run-pm/config.json")).unwrap();
    assert!(config.contains("\"progress_monitor\": true"), "{config}");

    let ckpt = d("run/checkpoint.safetensors");
    // `sasra eval --agent <agent> --checkpoint <ckpt>` on the bench's val_unseen into `out`.
    let eval = |agent: &str, ckpt: &str, out: &str| -> Vec<String> {
        [
            "eval",
            "--agent",
            agent,
            "--checkpoint",
            ckpt,
            "--split",
            &d("bench/val_unseen"),
            "--scenes",
            &d("bench/scenes"),
            "--out",
            &d(out),
        ]
        .iter()
        .map(|a| (*a).to_owned())
        .collect()
    };
    let table = sasra(&refs(&eval("cma", &ckpt, "eval")));
    assert!(
        table.contains("cma") && table.contains("episodes"),
        "{table}"
    );
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("eval/stats.json")).unwrap())
            .unwrap();
    assert_eq!(stats["num_episodes"], 18, "{stats}");

    // An evaluation is of these weights and these backbones: other backbones beside the same
    // checkpoint make another agent, whose run does not resume this one's results.
    let backbones = dir.join("run/backbones.safetensors");
    let good = std::fs::read(&backbones).unwrap();
    let mut other = good.clone();
    *other.last_mut().unwrap() ^= 1;
    std::fs::write(&backbones, &other).unwrap();
    let err = sasra_fails(&refs(&eval("cma", &ckpt, "eval")));
    assert!(err.contains("backbones_fnv1a"), "{err}");
    std::fs::write(&backbones, &good).unwrap();

    // The checkpoint holds a CMA model: asking for SASRA is refused, naming both.
    let err = sasra_fails(&refs(&eval("sasra", &ckpt, "eval2")));
    assert!(err.contains("cma") && err.contains("sasra"), "{err}");

    // Corrupt weights beside a good config and good backbones: the error names the file and
    // what is wrong with it.
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    for f in ["config.json", "backbones.safetensors"] {
        std::fs::copy(dir.join("run").join(f), bad.join(f)).unwrap();
    }
    let weights = std::fs::read(dir.join("run/checkpoint.safetensors")).unwrap();
    let bad_ckpt = bad.join("checkpoint.safetensors");
    std::fs::write(&bad_ckpt, &weights[..weights.len() / 2]).unwrap();
    let err = sasra_fails(&refs(&eval("cma", &bad_ckpt.to_string_lossy(), "eval-bad")));
    assert!(
        err.contains("bad/checkpoint.safetensors")
            && err.contains("truncated: tensor `")
            && err.contains("bytes short"),
        "{err}"
    );

    // A config that no longer fits the weights: the error names the tensor.
    let cfg_path = dir.join("run/config.json");
    let cfg = std::fs::read_to_string(&cfg_path).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&cfg).unwrap();
    value["hidden"] = serde_json::json!(48);
    std::fs::write(&cfg_path, value.to_string()).unwrap();
    let err = sasra_fails(&refs(&eval("cma", &ckpt, "eval3")));
    assert!(err.contains("shape") || err.contains("tensor"), "{err}");

    // Unknown config field.
    value["hidden_size"] = serde_json::json!(1);
    std::fs::write(&cfg_path, value.to_string()).unwrap();
    let err = sasra_fails(&refs(&eval("cma", &ckpt, "eval4")));
    assert!(
        err.contains("config.json") && err.contains("hidden_size"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn learned_agent_errors_are_clear() {
    let dir = temp_dir("agent-errors");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    let args = |agent: &'static str, ckpt: Option<String>| {
        let mut v = vec!["eval".to_owned(), "--agent".into(), agent.into()];
        if let Some(c) = ckpt {
            v.extend(["--checkpoint".into(), c]);
        }
        v.extend([
            "--split".into(),
            d("none"),
            "--scenes".into(),
            d("none"),
            "--out".into(),
            d("o"),
        ]);
        v
    };
    let run = |v: Vec<String>| sasra_fails(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let err = run(args("sasra", None));
    assert!(err.contains("--checkpoint"), "{err}");
    let err = run(args("random", Some(d("x.safetensors"))));
    assert!(err.contains("--checkpoint is for learned agents"), "{err}");
    let err = run(args("sasra", Some(d("missing/checkpoint.safetensors"))));
    assert!(
        err.contains("missing") && err.contains("config.json"),
        "{err}"
    );
    let err = run(args("gpt", None));
    assert!(
        err.contains("unknown agent") && err.contains("seq2seq"),
        "{err}"
    );

    // A split that is not there: the error names it.
    let err = sasra_fails(&[
        "train",
        "--model",
        "sasra",
        "--ablation",
        "no-had",
        "--preset",
        "tiny",
        "--split",
        &d("none"),
        "--scenes",
        &d("none"),
        "--out",
        &d("bad"),
        "--iterations",
        "1",
    ]);
    assert!(
        err.contains(&d("none")) && err.contains("no such split file or directory"),
        "{err}"
    );
    // A model option that the model does not take, refused before anything is read.
    let train_refused = |flags: &[&str]| {
        let (none, bad) = (d("none"), d("bad"));
        let (none, bad) = (none.as_str(), bad.as_str());
        let tail = [
            "--split",
            none,
            "--scenes",
            none,
            "--out",
            bad,
            "--iterations",
            "1",
        ];
        sasra_fails(&[&["train"][..], flags, &tail[..]].concat())
    };
    let err = train_refused(&["--model", "cma", "--ablation", "no-sm"]);
    assert!(
        err.contains("`ablation`") && err.contains("sasra only, not cma"),
        "{err}"
    );
    let err = train_refused(&["--model", "cma", "--map-position", "directional"]);
    assert!(
        err.contains("`map_position`") && err.contains("needs a model that reads the map"),
        "{err}"
    );
    let err = train_refused(&["--model", "seq2seq", "--progress-monitor"]);
    assert!(
        err.contains("`progress_monitor`") && err.contains("cma and cma-sm only, not seq2seq"),
        "{err}"
    );
    let err = sasra_fails(&["bench", "train", "--preset", "tiny", "somewhere"]);
    assert!(err.contains("no scene"), "{err}");
    let err = sasra_fails(&["bench", "map"]);
    assert!(err.contains("needs a scene"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_map_train_and_encoders_print_one_json_line() {
    let dir = temp_dir("agent-bench");
    let house = dir.join("h0").to_string_lossy().into_owned();
    sasra(&["scene", "gen", "--seed", "0", "--out", &house]);
    let line = sasra(&["bench", "map", &house, "--seconds", "0"]);
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    assert_eq!(v["bench"], "map");
    assert!(v["integrate_ms_per_frame"].as_f64().unwrap() > 0.0, "{v}");
    let line = sasra(&["bench", "train", "--preset", "tiny"]);
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    for key in ["iteration_s", "train_step_s", "step_ms", "params"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    // The training step is a part of the iteration (which encodes the frames first).
    assert!(
        v["train_step_s"].as_f64() <= v["iteration_s"].as_f64(),
        "{v}"
    );
    // The keys tools/sasra_torch.py --bench-encoders prints too.
    let line = sasra(&["bench", "encoders", "--preset", "tiny"]);
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    assert_eq!(v["bench"], "encoders");
    assert_eq!(v["frames"], 160);
    assert_eq!(v["pretrain_batch"], 32);
    for key in ["encode_s", "pretrain_step_s"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    // The CPU time the hypervisor took while it ran, where /proc/stat tells it.
    if Path::new("/proc/stat").is_file() {
        let steal = v["cpu_steal"].as_f64().expect("cpu_steal");
        assert!((0.0..=1.0).contains(&steal), "{v}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
