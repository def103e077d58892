//! `sasra data` on the real VLN-CE files in `shared/data`: the figures the data README gives
//! (computed there with Python), and a convert that keeps the content.

mod common;

use common::{sasra, sasra_fails, temp_dir, tiny_bench};
use std::path::{Path, PathBuf};

/// A real file; a missing one fails the test (never a silent pass).
fn real(split: &str, suffix: &str) -> PathBuf {
    let f = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/R2R_VLNCE_v1-3_preprocessed")
        .join(split)
        .join(format!("{split}{suffix}.json.gz"));
    assert!(
        f.is_file(),
        "{} is missing: the real VLN-CE R2R files are expected in ../shared/data beside the repository (CI always has them)",
        f.display()
    );
    f
}

#[test]
fn stats_of_the_real_val_unseen_are_the_published_ones() {
    let f = real("val_unseen", "");
    let out = sasra(&["data", "stats", f.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let s = &v["stats"];
    assert_eq!(s["episodes"], 1839);
    assert_eq!(s["scenes"], 11);
    assert!((s["geodesic_distance_m"]["mean"].as_f64().unwrap() - 8.90).abs() < 0.005);
    assert!((s["instruction_words"]["mean"].as_f64().unwrap() - 26.6).abs() < 0.05);
    let a = &s["expert_actions"];
    assert_eq!(
        [&a["stop"], &a["forward"], &a["left"], &a["right"]],
        [1839, 66285, 19656, 17679]
    );
    // Counted with Python from the same file.
    assert_eq!(s["distinct_words"], 1078);
    assert!((s["instruction_words"]["std"].as_f64().unwrap() - 11.468).abs() < 0.001);
    let table = sasra(&["data", "stats", f.to_str().unwrap()]);
    assert!(table.contains("8.90 ± 2.67"), "{table}");
    assert!(table.contains("26.6 ± 11.5"), "{table}");
    assert!(table.contains("5 .. 119"), "{table}");
    let distinct = table.lines().find(|l| l.starts_with("distinct words"));
    assert!(
        distinct.is_some_and(|l| l.trim_end().ends_with("1078")),
        "{table}"
    );
}

#[test]
fn convert_keeps_a_real_file_and_refuses_a_broken_one() {
    let (eps, gt) = (real("val_seen", ""), real("val_seen", "_gt"));
    let dir = temp_dir("data_convert");
    let (a, b) = (
        dir.join("val_seen.json.gz"),
        dir.join("val_seen_gt.json.gz"),
    );
    sasra(&[
        "data",
        "convert",
        eps.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    sasra(&["data", "convert", gt.to_str().unwrap(), b.to_str().unwrap()]);
    let before = sasra(&["data", "stats", eps.to_str().unwrap(), "--json"]);
    let after = sasra(&["data", "stats", a.to_str().unwrap(), "--json"]);
    let stats =
        |s: &str| serde_json::from_str::<serde_json::Value>(s.trim()).unwrap()["stats"].clone();
    assert_eq!(stats(&before), stats(&after));

    let truncated = dir.join("cut.json.gz");
    let bytes = std::fs::read(&eps).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let err = sasra_fails(&[
        "data",
        "convert",
        truncated.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    assert!(err.contains("cut.json.gz"), "{err}");
}

/// `sasra data shuffle`: the control split keeps every episode but gives it the instruction of
/// an episode on another path; the same seed writes the same bytes; `sasra eval` reads it.
#[test]
fn shuffle_writes_a_split_whose_instructions_come_from_other_paths() {
    let dir = temp_dir("data_shuffle");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    tiny_bench(&dir.join("bench"), 3);
    for out in ["a/val_unseen", "b/val_unseen"] {
        let said = sasra(&[
            "data",
            "shuffle",
            "--split",
            &d("bench/val_unseen"),
            "--out",
            &d(out),
            "--seed",
            "5",
        ]);
        assert!(said.contains("another path"), "{said}");
    }
    let bytes = |p: &str| std::fs::read(dir.join(p)).unwrap();
    assert!(bytes("a/val_unseen/val_unseen.json.gz") == bytes("b/val_unseen/val_unseen.json.gz"));
    let json = |p: &str| -> serde_json::Value {
        let out = sasra(&["data", "stats", &d(p), "--json"]);
        serde_json::from_str(out.trim()).unwrap()
    };
    // The same episodes and the same instruction statistics: only who gets which changed.
    let (real, shuffled) = (
        json("bench/val_unseen/val_unseen.json.gz"),
        json("a/val_unseen/val_unseen.json.gz"),
    );
    for key in ["episodes", "paths", "instruction_words", "expert_actions"] {
        assert_eq!(real["stats"][key], shuffled["stats"][key], "{key}");
    }
    assert_ne!(
        bytes("bench/val_unseen/val_unseen.json.gz"),
        bytes("a/val_unseen/val_unseen.json.gz")
    );
    let out = sasra(&[
        "eval",
        "--agent",
        "forward",
        "--split",
        &d("a/val_unseen"),
        "--scenes",
        &d("bench/scenes"),
        "--out",
        &d("eval"),
    ]);
    assert!(out.contains("forward"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_of_the_real_val_unseen_names_every_missing_scan() {
    let f = real("val_unseen", "");
    let dir = temp_dir("check-real");
    let scenes = dir.join("scene_datasets");
    std::fs::create_dir_all(&scenes).unwrap();
    let err = sasra_fails(&[
        "data",
        "check",
        "--split",
        f.to_str().unwrap(),
        "--scenes",
        scenes.to_str().unwrap(),
        "--json",
        dir.join("report.json").to_str().unwrap(),
    ]);
    assert!(err.contains("does not pass its checks"), "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["episodes"], 1839);
    assert_eq!(report["checked"], 0);
    let missing = report["missing_scenes"].as_object().unwrap();
    // The 11 val_unseen scans, each with its episodes (counted with Python from the file).
    assert_eq!(missing.len(), 11);
    assert_eq!(missing["mp3d/2azQ1b91cZZ/2azQ1b91cZZ.glb"], 252);
    assert_eq!(missing["mp3d/zsNo4HB9uLZ/zsNo4HB9uLZ.glb"], 300);
    assert_eq!(
        missing.values().map(|n| n.as_u64().unwrap()).sum::<u64>(),
        1839
    );
}

#[test]
fn check_of_a_generated_split_passes_and_of_a_broken_one_says_why() {
    let dir = temp_dir("check-gen");
    tiny_bench(&dir, 4);
    let split = dir.join("val_seen");
    let scenes = dir.join("scenes");
    let out = sasra(&[
        "data",
        "check",
        "--split",
        split.to_str().unwrap(),
        "--scenes",
        scenes.to_str().unwrap(),
    ]);
    assert!(
        out.contains("checked 12 of 12") && out.contains("every episode passes"),
        "{out}"
    );
    // Move one start into a wall's depth and make one file geodesic wrong.
    let file = split.join("val_seen.json.gz");
    let mut data = sasra_data::read_dataset(&file).unwrap();
    data.episodes[0].start_position[0] += 100.0;
    let truth = data.episodes[1].info.as_ref().unwrap().geodesic_distance;
    data.episodes[1].info.as_mut().unwrap().geodesic_distance = truth + 3.0;
    sasra_data::write_dataset(&data, &file).unwrap();
    let err = sasra_fails(&[
        "data",
        "check",
        "--split",
        split.to_str().unwrap(),
        "--scenes",
        scenes.to_str().unwrap(),
        "--json",
        dir.join("report.json").to_str().unwrap(),
    ]);
    assert!(err.contains("does not pass"), "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    let problems = &report["problems"];
    assert_eq!(problems["start off the navigable space"], 1, "{problems}");
    assert_eq!(
        problems["geodesic distance differs from the file's"], 1,
        "{problems}"
    );
    let first = &report["per_episode"][0];
    assert!(first["start_off_m"].as_f64().unwrap() > 90.0, "{first}");
}
