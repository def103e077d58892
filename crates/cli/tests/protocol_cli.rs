//! `sasra train --bench`: the whole protocol (teacher forcing with early stopping, then three
//! DAgger rounds) at the tiny preset, killed at several points and resumed to the same bytes,
//! and the errors a user meets.

mod common;

use common::{refs, sasra, sasra_fails, temp_dir, tiny_bench};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn protocol_args(bench: &str, out: &str, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "train",
        "--bench",
        bench,
        "--model",
        "sasra",
        "--preset",
        "tiny",
        "--out",
        out,
        "--train-episodes",
        "6",
        "--val-episodes",
        "3",
        "--max-epochs",
        "2",
        "--patience",
        "1",
        "--dagger-rounds",
        "3",
        "--dagger-epochs",
        "1",
        "--dagger-episodes",
        "3",
        "--batch-size",
        "3",
        "--min-lr",
        "1e-4",
        "--max-lr",
        "3e-3",
        "--lr-cycle-epochs",
        "2",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    v.extend(extra.iter().map(|s| (*s).to_owned()));
    v
}

/// Runs the binary with `SASRA_TEST_ABORT_AT=point`; it must die (abort) before finishing.
fn run_until_abort(args: &[String], point: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .env("SASRA_TEST_ABORT_AT", point)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("aborting"),
        "expected an abort at {point}:\n{stderr}"
    );
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(p)).unwrap()
}

/// The run `other` ended with the bytes of `run` (of `epochs` epochs): the weights and Adam's
/// state it ends with, the best epoch's weights, its results and state, and every
/// validation's episodes.
fn assert_same_outputs(run: &Path, other: &Path, epochs: usize) {
    for f in [
        "best/checkpoint.safetensors",
        "last/checkpoint.safetensors",
        "last/optimizer.bpk",
        "results.json",
        "state.json",
    ] {
        assert!(
            read(&run.join(f)) == read(&other.join(f)),
            "{f} differs between the uninterrupted and the interrupted run"
        );
    }
    for i in 0..epochs {
        let f = format!("val/epoch_{i:03}/episodes.jsonl");
        assert!(read(&run.join(&f)) == read(&other.join(&f)), "{f} differs");
    }
}

#[test]
fn the_whole_protocol_runs_and_a_killed_run_resumes_to_the_same_bytes() {
    let dir = temp_dir("protocol");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 0);

    // A: uninterrupted.
    let a = protocol_args(&d("bench"), &d("a"), &[]);
    let out = sasra(&refs(&a));
    assert!(out.contains("best epoch"), "{out}");
    let run = dir.join("a");
    for f in [
        "run.json",
        "state.json",
        "results.json",
        "log.jsonl",
        "store.redb",
        "best/checkpoint.safetensors",
        "best/config.json",
        "best/backbones.safetensors",
        "last/checkpoint.safetensors",
        "last/optimizer.bpk",
        "val_seen/val_seen.json.gz",
        "val_seen/val_seen_gt.json.gz",
    ] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    let results = json(&run.join("results.json"));
    let epochs = results["epochs"].as_array().unwrap();
    // Teacher forcing: 1 or 2 epochs (patience 1), then one epoch per DAgger round.
    let rounds: Vec<u64> = epochs
        .iter()
        .map(|e| e["round"].as_u64().unwrap())
        .collect();
    let tf = rounds.iter().filter(|&&r| r == 0).count();
    assert!((1..=2).contains(&tf), "{rounds:?}");
    assert_eq!(&rounds[tf..], &[1, 2, 3], "{rounds:?}");
    assert_eq!(results["finished"], true);
    for (i, e) in epochs.iter().enumerate() {
        let val = &e["val"];
        assert_eq!(val["num_episodes"], 3, "epoch {i}: {val}");
        for key in ["success", "spl", "ndtw", "distance_to_goal"] {
            assert!(val[key].is_number(), "epoch {i} has no {key}");
        }
        assert!(
            run.join(format!("val/epoch_{i:03}/stats.json")).is_file(),
            "epoch {i}'s validation files"
        );
    }
    // The best epoch is the one with the highest SPL (SR breaks ties).
    let best = results["best_epoch"].as_u64().unwrap() as usize;
    let key = |e: &serde_json::Value| {
        (
            e["val"]["spl"].as_f64().unwrap(),
            e["val"]["success"].as_f64().unwrap(),
        )
    };
    for e in epochs {
        assert!(key(e) <= key(&epochs[best]), "epoch {e} beats the best");
    }
    assert_eq!(
        read(&run.join("best/checkpoint.safetensors")),
        read(&run.join(format!(
            "checkpoints/epoch_{best:03}/checkpoint.safetensors"
        )))
    );
    // The log has every iteration, each collection with its beta, and each validation.
    let log = std::fs::read_to_string(run.join("log.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let event = |name: &'static str| lines.iter().filter(move |l| l["event"] == name);
    let betas: Vec<f64> = event("collect")
        .map(|l| l["beta"].as_f64().unwrap())
        .collect();
    assert_eq!(betas, vec![1.0, 0.75, 0.5625, 0.421875]);
    for c in event("collect") {
        let bps = c["bytes_per_step"].as_f64().unwrap();
        assert!(bps > 0.0 && bps < 10_000.0, "{c}");
    }
    assert_eq!(event("validation").count(), epochs.len());
    let iterations: u64 = epochs
        .iter()
        .map(|e| e["iterations"].as_u64().unwrap())
        .sum();
    assert_eq!(event("iteration").count() as u64, iterations);
    tensorboard_sees(&run.join("events"), iterations as usize, epochs.len());

    // B: killed at several points (mid-collection, mid-epoch, mid-validation, mid-DAgger
    // collection, mid-DAgger epoch), resumed each time, then run to the end. It commits a
    // checkpoint after every iteration, so its killed epochs resume where they were.
    let b = protocol_args(&d("bench"), &d("b"), &["--save-every", "0"]);
    let last_tf = tf - 1;
    for point in [
        "collect0:5".to_owned(),
        "train0:1".to_owned(),
        "validate0:2".to_owned(),
        "collect1:2".to_owned(),
        format!("train{}:1", last_tf + 2),
        format!("validate{}:1", last_tf + 3),
    ] {
        run_until_abort(&b, &point);
    }
    sasra(&refs(&b));
    let other = dir.join("b");
    assert_same_outputs(&run, &other, epochs.len());
    // Both killed epochs went on from their second batch, and the epoch's line says so.
    let log = std::fs::read_to_string(other.join("log.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let resumed: Vec<(u64, u64)> = lines
        .iter()
        .filter(|l| l["event"] == "epoch_resumed")
        .map(|l| (l["epoch"].as_u64().unwrap(), l["batches"].as_u64().unwrap()))
        .collect();
    assert_eq!(resumed, vec![(0, 1), (last_tf as u64 + 2, 1)], "{log}");
    let segments = |epoch: u64| {
        lines
            .iter()
            .find(|l| l["event"] == "epoch" && l["epoch"] == epoch)
            .map(|l| l["segments"].as_u64().unwrap())
    };
    assert_eq!(segments(0), Some(2));
    assert_eq!(segments(last_tf as u64 + 1), Some(1));
    let names: Vec<String> = std::fs::read_dir(other.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.starts_with("partial")), "{names:?}");

    // Re-running a finished run changes nothing; a changed option is refused by name.
    sasra(&refs(&a));
    assert_eq!(json(&run.join("results.json")), results);
    let changed = protocol_args(&d("bench"), &d("a"), &["--dagger-beta", "0.5"]);
    let err = sasra_fails(&refs(&changed));
    assert!(
        err.contains("protocol.dagger_beta") && err.contains("--dagger-beta"),
        "{err}"
    );
    assert!(err.contains("0.75") && err.contains("0.5"), "{err}");
    // The shard count is recorded: without --shards a resumed run keeps it, another is refused.
    let shards = json(&run.join("run.json"))["shards"].as_u64().unwrap();
    let other_count = (shards + 1).to_string();
    let changed = protocol_args(&d("bench"), &d("a"), &["--shards", &other_count]);
    let err = sasra_fails(&refs(&changed));
    assert!(err.contains("shards") && err.contains("--shards"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Kill instants in seconds after a process starts, from a fixed seed: a 64-bit LCG (Knuth's
/// MMIX constants), its top 53 bits scaled into `[lo, hi)`.
struct KillClock {
    state: u64,
}

impl KillClock {
    fn next_s(&mut self, lo: f64, hi: f64) -> f64 {
        self.state = self
            .state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * (self.state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Starts `sasra args` and SIGKILLs it `after` its start unless it ends first; returns its
/// exit status when it ended by itself, its stderr going to `stderr`.
fn run_or_kill(
    args: &[String],
    after: Duration,
    stderr: &Path,
) -> Option<std::process::ExitStatus> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(stderr).unwrap())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + after;
    while Instant::now() < deadline {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // `Child::kill` is SIGKILL on unix: no handler runs, no buffer is flushed.
    child.kill().unwrap();
    child.wait().unwrap();
    None
}

/// The protocol SIGKILLed at instants nobody chose, not just at the named points right after a
/// commit: wherever a kill lands (inside a redb transaction, half-way through writing a
/// checkpoint, Adam's state, state.json or a validation's files, between a write and its
/// rename), re-running the same command until it finishes ends with the bytes of a run never
/// killed. Catches a commit that is not atomic (a torn state.json or checkpoint read back on
/// resume), an output written in place rather than renamed over, a resume that redoes or
/// skips a unit's side effects (a batch of trajectories stored twice, an epoch's data order or
/// RNG not restored), and a partial checkpoint left behind and trusted.
///
/// The protocol is the tiny one of the test above cut to one teacher-forcing epoch, one
/// DAgger round and one validation episode, so that every kind of unit is there and the test
/// stays short. The kill instants come from a fixed seed, as fractions of the uninterrupted
/// run's duration (so they spread over its units on a slow machine as on a fast one): each
/// process is killed that long after it starts, until `KILLS` have been, and the last runs to
/// the end. Where each kill lands depends on the machine; the bytes must not.
#[test]
fn a_run_killed_at_seeded_random_instants_resumes_to_the_same_bytes() {
    const KILLS: usize = 8;
    let dir = temp_dir("protocol-kill");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 0);
    let small = |out: &str, extra: &[&str]| {
        let mut args = protocol_args(&d("bench"), &d(out), extra);
        for (flag, value) in [
            ("--max-epochs", "1"),
            ("--dagger-rounds", "1"),
            ("--val-episodes", "1"),
        ] {
            let at = args.iter().position(|a| a == flag).unwrap();
            args[at + 1] = value.into();
        }
        args
    };
    let started = Instant::now();
    sasra(&refs(&small("a", &[])));
    let whole_s = started.elapsed().as_secs_f64();
    // Mid-epoch checkpoints after every iteration, so kills land in those too and resume
    // inside an epoch.
    let b = small("b", &["--save-every", "0"]);
    let mut clock = KillClock { state: 0x5a5a_2024 };
    let mut killed = 0;
    let mut starts = 0;
    let (status, stderr) = loop {
        starts += 1;
        let stderr = dir.join(format!("stderr-{starts}"));
        // Up to a third of the whole run: past its longest unit (the validation).
        let after = if killed < KILLS {
            clock.next_s(0.2, (whole_s / 3.0).max(1.0))
        } else {
            3600.0
        };
        match run_or_kill(&b, Duration::from_secs_f64(after), &stderr) {
            Some(status) => break (status, stderr),
            None => killed += 1,
        }
    };
    assert!(
        status.success(),
        "the resumed run failed after {killed} kills:\n{}",
        std::fs::read_to_string(&stderr).unwrap_or_default()
    );
    assert!(killed > 0, "the run ended before the first kill");
    let run = dir.join("a");
    let epochs = json(&run.join("results.json"))["epochs"]
        .as_array()
        .unwrap()
        .len();
    assert_same_outputs(&run, &dir.join("b"), epochs);
    // Where the kills left the run, as each re-run found it (for whoever reads the output).
    let log = std::fs::read_to_string(dir.join("b/log.jsonl")).unwrap();
    let found: Vec<String> = log
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|l| l["event"] == "open")
        .map(|l| {
            let s = &l["state"];
            let epochs = s["epochs"].as_array().map_or(0, Vec::len);
            let batches = &s["partial"]["batches"];
            format!(
                "collected {} epochs {epochs} partial {batches}",
                s["collected"]
            )
        })
        .collect();
    let torn = log
        .lines()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_err())
        .count();
    eprintln!(
        "{killed} kills over {starts} starts ({whole_s:.1} s uninterrupted); the re-runs \
         found: {found:#?}; {torn} torn log lines"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The run's TensorBoard files as TensorBoard itself loads them (tools/read_tfevents.py):
/// a loss and an LR per iteration, each validation's metrics per epoch. Skipped, saying so,
/// where the `tensorboard` package is missing, unless `SASRA_REQUIRE_TENSORBOARD=1` (CI).
fn tensorboard_sees(events: &Path, iterations: usize, epochs: usize) {
    let python = std::env::var("SASRA_PYTHON").unwrap_or_else(|_| "python3".into());
    let have = Command::new(&python)
        .args(["-c", "import tensorboard"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var("SASRA_REQUIRE_TENSORBOARD").as_deref() != Ok("1"),
            "`{python} -m pip install tensorboard` to check the event files"
        );
        eprintln!("skipped the TensorBoard check: `{python}` cannot import tensorboard");
        return;
    }
    let tool = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tools/read_tfevents.py");
    let out = Command::new(&python)
        .arg(tool)
        .arg("events")
        .arg(events)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let parsed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let acc = &parsed[0]["accumulator"];
    let count = |tag: &str| acc[tag].as_array().map_or(0, Vec::len);
    assert_eq!(count("train/loss"), iterations, "{acc}");
    assert_eq!(count("train/lr"), iterations);
    for tag in [
        "val_seen/SR",
        "val_seen/SPL",
        "val_seen/nDTW",
        "val_seen/NE",
    ] {
        assert_eq!(count(tag), epochs, "{tag}");
    }
    assert_eq!(count("throughput/collect_episodes_per_s"), 4);
}

#[test]
fn protocol_errors_name_the_file_and_the_field() {
    let dir = temp_dir("protocol-errors");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 2);
    // A benchmark directory without val_seen.
    std::fs::create_dir_all(dir.join("partial")).unwrap();
    std::fs::rename(dir.join("bench/train"), dir.join("partial/train")).unwrap();
    std::fs::rename(dir.join("bench/scenes"), dir.join("partial/scenes")).unwrap();
    let err = sasra_fails(&refs(&protocol_args(&d("partial"), &d("r"), &[])));
    assert!(err.contains("val_seen"), "{err}");
    std::fs::rename(dir.join("partial/train"), dir.join("bench/train")).unwrap();
    std::fs::rename(dir.join("partial/scenes"), dir.join("bench/scenes")).unwrap();

    // A store of another model is refused, naming the field.
    let args = protocol_args(&d("bench"), &d("r"), &["--regime", "tf"]);
    run_until_abort(&args, "validate0:1");
    for f in ["run.json", "state.json"] {
        std::fs::remove_file(dir.join("r").join(f)).unwrap();
    }
    let mut other = protocol_args(&d("bench"), &d("r"), &["--regime", "tf"]);
    let at = other.iter().position(|a| a == "sasra").unwrap();
    other[at] = "seq2seq".into();
    let err = sasra_fails(&refs(&other));
    assert!(
        err.contains("store.redb") && err.contains("model.kind") && err.contains("seq2seq"),
        "{err}"
    );

    // A truncated checkpoint is an error naming the file.
    let run = dir.join("r2");
    let args = protocol_args(&d("bench"), &d("r2"), &["--regime", "tf"]);
    run_until_abort(&args, "validate0:1");
    let ckpt = run.join("checkpoints/epoch_000/checkpoint.safetensors");
    let good = read(&ckpt);
    std::fs::write(&ckpt, &good[..good.len() / 2]).unwrap();
    let err = sasra_fails(&refs(&args));
    assert!(err.contains("epoch_000/checkpoint.safetensors"), "{err}");

    // A damaged store is an error naming the file, never used.
    let store = run.join("store.redb");
    let mut bytes = read(&store);
    let n = bytes.len();
    for b in &mut bytes[n / 4..n - 64] {
        *b = 0xa5;
    }
    std::fs::write(&store, &bytes).unwrap();
    std::fs::write(&ckpt, &good).unwrap();
    let err = sasra_fails(&refs(&args));
    assert!(err.contains("store.redb"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_takes_the_trajectories_of_another_that_sees_the_same_observations() {
    let dir = temp_dir("protocol-store-from");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 3);
    let model = |kind: &str, out: &str, extra: &[&str]| {
        let mut v = protocol_args(&d("bench"), &d(out), &["--regime", "tf"]);
        let at = v.iter().position(|a| a == "sasra").unwrap();
        v[at] = kind.into();
        let at = v.iter().position(|a| a == "--max-epochs").unwrap();
        v[at + 1] = "1".into();
        v.extend(extra.iter().map(|s| (*s).to_owned()));
        v
    };
    sasra(&refs(&model("seq2seq", "s2s", &[])));
    // CMA from Seq2Seq's store, and CMA collecting its own: the same training bytes.
    sasra(&refs(&model("cma", "shared", &["--store-from", &d("s2s")])));
    sasra(&refs(&model("cma", "own", &[])));
    let ckpt = "last/checkpoint.safetensors";
    assert_eq!(
        read(&dir.join("shared").join(ckpt)),
        read(&dir.join("own").join(ckpt))
    );
    let log = String::from_utf8(read(&dir.join("shared/log.jsonl"))).unwrap();
    let import = log
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["event"] == "store_import")
        .expect("a store_import line");
    assert_eq!(import["trajectories"], 6, "{import}");
    assert!(
        !log.contains("\"event\":\"collect\""),
        "nothing left to collect: {log}"
    );
    // Resuming the finished run with the flag does nothing new.
    sasra(&refs(&model("cma", "shared", &["--store-from", &d("s2s")])));

    // A model with a map sees other observations; another training subset is other episodes.
    let err = sasra_fails(&refs(&model("sasra", "m", &["--store-from", &d("s2s")])));
    assert!(
        err.contains("store-from") || err.contains("store_from"),
        "{err}"
    );
    assert!(
        err.contains("observations.") && err.contains("s2s"),
        "{err}"
    );
    // Another training subset: the episodes the source holds are copied, the rest collected.
    let mut fewer = model("cma", "f", &["--store-from", &d("s2s/store.redb")]);
    let at = fewer.iter().position(|a| a == "--train-episodes").unwrap();
    fewer[at + 1] = "4".into();
    sasra(&refs(&fewer));
    let log = String::from_utf8(read(&dir.join("f/log.jsonl"))).unwrap();
    let lines: Vec<serde_json::Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let count = |event: &str, key: &str| -> u64 {
        lines
            .iter()
            .filter(|v| v["event"] == event)
            .map(|v| v[key].as_u64().unwrap())
            .sum()
    };
    assert_eq!(
        count("store_import", "trajectories") + count("collect", "episodes"),
        4,
        "{log}"
    );
    // Another seed draws other encoders.
    let err = sasra_fails(&refs(&model(
        "cma",
        "h",
        &["--store-from", &d("s2s"), "--seed", "1"],
    )));
    assert!(err.contains("backbones") || err.contains("seed"), "{err}");
    let err = sasra_fails(&refs(&model("cma", "g", &["--store-from", &d("nowhere")])));
    assert!(
        err.contains("nowhere") && err.contains("no such file"),
        "{err}"
    );
    // A DAgger run from a checkpoint takes its teacher-forcing run's trajectories as round 0
    // and trains over them and its round (the paper's aggregated dataset): one round of 3
    // episodes over 6 + 3 trajectories is 3 batches of 3; without --store-from, 1.
    let dagger = |out: &str, extra: &[&str]| {
        let mut v = model(
            "seq2seq",
            out,
            &["--from", &d("s2s/best/checkpoint.safetensors")],
        );
        let at = v.iter().position(|a| a == "--regime").unwrap();
        v[at + 1] = "dagger".into();
        let at = v.iter().position(|a| a == "--dagger-rounds").unwrap();
        v[at + 1] = "1".into();
        v.extend(extra.iter().map(|s| (*s).to_owned()));
        v
    };
    let iterations = |run: &str| -> Vec<u64> {
        json(&dir.join(run).join("results.json"))["epochs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["iterations"].as_u64().unwrap())
            .collect()
    };
    sasra(&refs(&dagger("dg", &["--store-from", &d("s2s")])));
    assert_eq!(iterations("dg"), [3]);
    let log = String::from_utf8(read(&dir.join("dg/log.jsonl"))).unwrap();
    assert!(log.contains("\"event\":\"store_import\""), "{log}");
    sasra(&refs(&dagger("dv", &[])));
    assert_eq!(iterations("dv"), [1]);
    // A source without this run's episodes is refused, counting them.
    let mut other = dagger("dx", &["--store-from", &d("f")]);
    let at = other.iter().position(|a| a == "--train-episodes").unwrap();
    other[at + 1] = "6".into();
    let err = sasra_fails(&refs(&other));
    assert!(
        err.contains("store_from") && err.contains("have no teacher-forcing trajectory"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tmpfs mounted for one test, unmounted when dropped.
struct SmallDisk {
    dir: std::path::PathBuf,
}

impl SmallDisk {
    /// Mounts a tmpfs of `mib` MiB at `dir`; `None` where mounting is not allowed (not root,
    /// or a container without the right), which fails the test under
    /// `SASRA_REQUIRE_FULL_DISK=1` (CI, as root).
    fn mount(dir: &Path, mib: usize) -> Option<SmallDisk> {
        std::fs::create_dir_all(dir).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={mib}m"), "tmpfs"])
            .arg(dir)
            .output();
        match out {
            Ok(o) if o.status.success() => Some(SmallDisk {
                dir: dir.to_owned(),
            }),
            other => {
                let why = match other {
                    Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                    Err(e) => e.to_string(),
                };
                assert!(
                    std::env::var("SASRA_REQUIRE_FULL_DISK").as_deref() != Ok("1"),
                    "SASRA_REQUIRE_FULL_DISK=1 but a tmpfs cannot be mounted: {why}"
                );
                eprintln!("skipped: a tmpfs cannot be mounted here ({why})");
                None
            }
        }
    }

    /// Grows the filesystem to `mib` MiB, keeping its files (freeing space, as a user would).
    fn grow(&self, mib: usize) {
        let st = Command::new("mount")
            .args(["-o", &format!("remount,size={mib}m")])
            .arg(&self.dir)
            .status()
            .unwrap();
        assert!(st.success(), "remount to {mib} MiB failed");
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.dir).status();
    }
}

/// A run whose disk fills up fails with an error naming the file it could not write, never a
/// panic, wherever the disk happens to fill (the store, a checkpoint, Adam's state, a
/// validation); after space is freed the same command resumes, and it ends with the bytes of a
/// run that never ran short. The filesystem is a tmpfs grown by 1 MiB after each failure.
#[test]
fn a_full_disk_is_an_error_and_the_run_resumes_once_space_is_freed() {
    let dir = temp_dir("protocol-disk");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    let Some(disk) = SmallDisk::mount(&dir.join("disk"), 1) else {
        return;
    };
    tiny_bench(&dir.join("bench"), 0);
    // One DAgger round instead of three: the disk fills in every kind of write all the same.
    let one_round = |out: &str| {
        let mut args = protocol_args(&d("bench"), out, &[]);
        let at = args.iter().position(|a| a == "--dagger-rounds").unwrap();
        args[at + 1] = "1".into();
        args
    };
    let a = one_round(&d("a"));
    sasra(&refs(&a));
    let b = one_round(&d("disk/run"));
    let mut failures = Vec::new();
    for mib in 2..=40 {
        let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
            .args(&b)
            .output()
            .unwrap();
        if out.status.success() {
            break;
        }
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(!stderr.contains("panicked"), "a panic:\n{stderr}");
        let error = stderr
            .lines()
            .find(|l| l.starts_with("error: "))
            .unwrap_or_else(|| panic!("no error line:\n{stderr}"))
            .to_owned();
        assert!(
            error.contains("No space left on device") && error.contains("disk/run/"),
            "the error names neither the file nor the cause: {error}"
        );
        failures.push(error);
        disk.grow(mib);
    }
    assert!(
        failures.len() >= 3,
        "the disk filled only {} times: {failures:#?}",
        failures.len()
    );
    // The run with room and the one that ran out of it.
    assert_same_outputs(&dir.join("a"), &dir.join("disk/run"), 0);
    let log = std::fs::read_to_string(dir.join("disk/run/log.jsonl")).unwrap();
    for line in log.lines() {
        assert!(
            serde_json::from_str::<serde_json::Value>(line).is_ok(),
            "a torn line in log.jsonl: {line}"
        );
    }
    drop(disk);
    let _ = std::fs::remove_dir_all(&dir);
}
