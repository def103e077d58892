//! `sasra pretrain` end to end on the tiny benchmark: held-out metrics with intervals, a kill
//! and resume to the same bytes, options checked, and the encoders used by `sasra train`.

mod common;

use common::{sasra, sasra_fails, temp_dir, tiny_bench};
use std::path::Path;
use std::process::Command;

fn args<'a>(bench: &'a str, out: &'a str, epochs: &'a str) -> Vec<&'a str> {
    vec![
        "pretrain",
        "--bench",
        bench,
        "--preset",
        "tiny",
        "--out",
        out,
        "--frames",
        "48",
        "--val-frames",
        "24",
        "--epochs",
        epochs,
        "--batch-size",
        "16",
    ]
}

/// `sasra train` of SASRA by teacher forcing for one epoch on `bench` into `out`: `episodes`
/// training and validation episodes in batches of that many, with `extra` flags.
fn train_args(
    bench: &str,
    preset: &str,
    out: &Path,
    episodes: &str,
    extra: &[&str],
) -> Vec<String> {
    let out = out.to_string_lossy();
    let base = [
        "train",
        "--bench",
        bench,
        "--model",
        "sasra",
        "--preset",
        preset,
        "--out",
        &out,
        "--regime",
        "tf",
        "--train-episodes",
        episodes,
        "--val-episodes",
        episodes,
        "--max-epochs",
        "1",
        "--batch-size",
        episodes,
    ];
    base.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn pretraining_measures_against_the_probe_resumes_and_feeds_training() {
    let dir = temp_dir("pretrain");
    let bench = dir.join("bench");
    tiny_bench(&bench, 0);
    let b = bench.to_string_lossy().to_string();
    let (a_dir, k_dir) = (dir.join("a"), dir.join("k"));
    let (a, k) = (
        a_dir.to_string_lossy().to_string(),
        k_dir.to_string_lossy().to_string(),
    );

    let said = sasra(&args(&b, &a, "2"));
    assert!(said.contains("patch_class_macro_f1"), "{said}");
    let results: serde_json::Value =
        serde_json::from_slice(&read(&a_dir.join("results.json"))).unwrap();
    assert_eq!(results["val_frames"], 24);
    assert_eq!(results["train_frames"], 48);
    for name in [
        "patch_class_macro_f1",
        "layout_navigable_iou",
        "layout_cell_accuracy",
        "room_type_accuracy",
        "free_distance_mae_m",
    ] {
        let m = &results["metrics"][name];
        for arm in ["pretrained", "probe", "difference"] {
            let i = &m[arm];
            let (lo, mean, hi) = (
                i["lo"].as_f64().unwrap(),
                i["mean"].as_f64().unwrap(),
                i["hi"].as_f64().unwrap(),
            );
            assert!(
                lo <= mean + 1e-12 && mean <= hi + 1e-12,
                "{name} {arm}: {i}"
            );
        }
    }
    let log = String::from_utf8(read(&a_dir.join("log.jsonl"))).unwrap();
    assert_eq!(log.lines().count(), 4, "two epochs x two arms:\n{log}");

    // Killed in its second epoch, resumed: the same bytes as the run that was never killed.
    let killed = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args(&b, &k, "2"))
        .env("SASRA_TEST_ABORT_AT", "pretrain1:2")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the abort hook did not fire");
    assert!(!k_dir.join("results.json").exists());
    sasra(&args(&b, &k, "2"));
    for f in [
        "results.json",
        "backbones.safetensors",
        "state.json",
        "log.jsonl",
    ] {
        assert!(
            read(&a_dir.join(f)) == read(&k_dir.join(f)),
            "{f} differs after a resume"
        );
    }

    // Other options on the same directory are refused, naming the field.
    let err = sasra_fails(&args(&b, &a, "3"));
    assert!(err.contains("`epochs`"), "{err}");

    // Training with the pretrained encoders: copied into the run, which says so in run.json.
    let run = dir.join("run");
    let train = |backbones: &Path, preset: &str, out: &Path| -> Vec<String> {
        let backbones = backbones.to_string_lossy();
        train_args(&b, preset, out, "2", &["--backbones", &backbones])
    };
    let pre = a_dir.join("backbones.safetensors");
    sasra(&common::refs(&train(&pre, "tiny", &run)));
    assert!(read(&run.join("backbones.safetensors")) == read(&pre));
    assert!(read(&run.join("best/backbones.safetensors")) == read(&pre));
    let cfg: serde_json::Value = serde_json::from_slice(&read(&run.join("run.json"))).unwrap();
    let digest = format!("{:016x}", sasra_fnv(&read(&pre)));
    assert_eq!(cfg["backbones"], digest.as_str());

    // Other encoders on the same run, or encoders of another preset, are refused.
    let other = dir.join("other.safetensors");
    std::fs::copy(
        k_dir.join("checkpoints/epoch_001/probe/net.safetensors"),
        &other,
    )
    .unwrap();
    let err = sasra_fails(&common::refs(&train(&other, "tiny", &run)));
    assert!(err.contains("other.safetensors"), "{err}");
    let err = sasra_fails(&common::refs(&train(&pre, "quick", &dir.join("q"))));
    assert!(err.contains("backbones.safetensors"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// FNV-1a, as run.json's content hashes are made.
fn sasra_fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `sasra train --backbone resnet50` with weights in torchvision's layout: converted into the
/// run (whose identity is their hash), recorded in its config, resumed, and checked.
#[test]
fn train_takes_torchvision_resnet50_weights() {
    use sasra_model::{backend, config::BackboneKind, Backbones, ModelConfig, ResNet};

    let dir = temp_dir("resnet50");
    let bench = dir.join("bench");
    tiny_bench(&bench, 0);
    let b = bench.to_string_lossy().into_owned();
    let device = backend::cpu();
    // Written by our writer: the loader's parity with torchvision's own file is
    // crates/model/tests/resnet50.rs.
    let (rgb, depth) = (dir.join("rgb.safetensors"), dir.join("depth.safetensors"));
    ResNet::resnet50(3, &device).save_torchvision(&rgb).unwrap();
    ResNet::resnet50(1, &device)
        .save_torchvision(&depth)
        .unwrap();
    let run = dir.join("run");
    let args = |extra: &[&str]| train_args(&b, "tiny", &run, "1", extra);
    let (rgb_s, depth_s) = (rgb.to_string_lossy(), depth.to_string_lossy());
    let weights = [
        "--backbone",
        "resnet50",
        "--rgb-weights",
        &rgb_s,
        "--depth-weights",
        &depth_s,
    ];

    let err = sasra_fails(&common::refs(&args(&weights[2..])));
    assert!(err.contains("--backbone resnet50"), "{err}");
    let damaged = dir.join("damaged.safetensors");
    std::fs::write(&damaged, &read(&rgb)[..4096]).unwrap();
    let err = sasra_fails(&common::refs(&args(&[
        "--backbone",
        "resnet50",
        "--rgb-weights",
        &damaged.to_string_lossy(),
    ])));
    assert!(err.contains("damaged.safetensors"), "{err}");
    assert!(
        !run.join("run.json").exists(),
        "nothing written for a bad file"
    );

    sasra(&common::refs(&args(&weights)));
    let cfg: ModelConfig =
        serde_json::from_slice(&read(&run.join("best/config.json"))).expect("config.json");
    assert_eq!(cfg.backbone, BackboneKind::ResNet50);
    assert_eq!(cfg.rgb_channels, 2048);
    let stored = Backbones::new(&cfg, &device, 0)
        .unwrap()
        .load(&run.join("best/backbones.safetensors"))
        .expect("the run's backbones load as a checkpoint's evaluation loads them");
    let file = ResNet::resnet50(3, &device).load_torchvision(&rgb).unwrap();
    let stem = |r: &ResNet| r.conv1.weight.val().to_data();
    assert_eq!(stem(stored.resnet_rgb.as_ref().unwrap()), stem(&file));
    let record: serde_json::Value = serde_json::from_slice(&read(&run.join("run.json"))).unwrap();
    let digest = format!(
        "{:016x}",
        sasra_fnv(&read(&run.join("backbones.safetensors")))
    );
    assert_eq!(record["backbones"], digest.as_str());

    // The same files resume the run; other weights are refused.
    let before = read(&run.join("run.json"));
    sasra(&common::refs(&args(&weights)));
    assert!(read(&run.join("run.json")) == before);
    let err = sasra_fails(&common::refs(&args(&[
        "--backbone",
        "resnet50",
        "--rgb-weights",
        &depth_s,
    ])));
    assert!(
        err.contains("depth.safetensors") && err.contains("`conv1.weight` has shape [64, 1, 7, 7]"),
        "{err}"
    );
    let err = sasra_fails(&common::refs(&args(&weights[..4])));
    assert!(
        err.contains("not the encoders this run was made with"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
