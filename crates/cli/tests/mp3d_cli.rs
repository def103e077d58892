//! `sasra scene export --layout mp3d`: a generated house written as a Matterport3D scan in
//! Habitat's layout (z-up glb, a semantic PLY with object ids only, the `.house` that classes
//! them) renders, read back with `--up z`, the same RGB, depth and semantic images as the house.

mod common;

use common::{sasra, temp_dir};

#[test]
fn a_house_exported_as_an_mp3d_scan_renders_the_same_images() {
    let dir = temp_dir("mp3d");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    sasra(&["scene", "gen", "--seed", "4", "--out", &d("house")]);
    let said = sasra(&[
        "scene",
        "export",
        &d("house"),
        "--out",
        &d("mp3d/scan4"),
        "--layout",
        "mp3d",
    ]);
    for f in ["scan4.glb", "scan4_semantic.ply", "scan4.house"] {
        assert!(said.contains(f), "{said}");
        assert!(dir.join("mp3d/scan4").join(f).is_file(), "{f}");
    }
    let render = |scene: &str, up: &str, out: &str| {
        sasra(&[
            "render",
            &d(scene),
            "--up",
            up,
            "--position",
            "2.1,0,3.4",
            "--size",
            "64",
            "--out",
            &d(out),
        ])
    };
    render("house", "y", "house-frame");
    render("mp3d/scan4/scan4_semantic.ply", "z", "ply-frame");
    render("mp3d/scan4/scan4.glb", "z", "glb-frame");
    for f in ["rgb.png", "depth.png", "semantic.png"] {
        let house = std::fs::read(dir.join("house-frame").join(f)).unwrap();
        assert_eq!(
            house,
            std::fs::read(dir.join("ply-frame").join(f)).unwrap(),
            "{f}"
        );
        assert_eq!(
            house,
            std::fs::read(dir.join("glb-frame").join(f)).unwrap(),
            "{f}"
        );
    }
}

/// The tiny benchmark's val_unseen run on its houses exported as Matterport scans: episodes
/// whose `scene_id` is `mp3d/{scan}/{scan}.glb`, as R2R-CE's are, resolve under `--scenes`,
/// load in Habitat's frame, and the oracle reaches every goal.
#[test]
fn episodes_on_mp3d_scans_run_in_habitats_frame() {
    let dir = temp_dir("mp3d-bench");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    common::tiny_bench(&dir.join("bench"), 5);
    let split_file = dir.join("bench/val_unseen/val_unseen.json.gz");
    let mut dataset = sasra_data::read_dataset(&split_file).unwrap();
    let mut scans = std::collections::BTreeMap::new();
    for ep in &mut dataset.episodes {
        // house_<seed>/house.json -> mp3d/house_<seed>/house_<seed>.glb
        let house = ep.scene_id.split('/').next().unwrap().to_owned();
        scans.insert(house.clone(), ());
        ep.scene_id = format!("mp3d/{house}/{house}.glb");
    }
    for house in scans.keys() {
        sasra(&[
            "scene",
            "export",
            &d(&format!("bench/scenes/{house}")),
            "--out",
            &d(&format!("scans/mp3d/{house}")),
            "--layout",
            "mp3d",
        ]);
    }
    let split = dir.join("mp3d_unseen");
    std::fs::create_dir_all(&split).unwrap();
    sasra_data::write_dataset(&dataset, &split.join("mp3d_unseen.json.gz")).unwrap();
    std::fs::copy(
        dir.join("bench/val_unseen/val_unseen_gt.json.gz"),
        split.join("mp3d_unseen_gt.json.gz"),
    )
    .unwrap();
    // `data check` on the stand-in scans: starts and goals on their navigable space, geodesics
    // within tolerance of the file's (computed on the houses), the expert arrives. A reference
    // point may fall off: the space built from triangles loses a cell along obstacle edges
    // that the one built from the house's solids keeps.
    common::sasra_fails_or_passes(&[
        "data",
        "check",
        "--split",
        &d("mp3d_unseen"),
        "--scenes",
        &d("scans"),
        "--json",
        &d("check.json"),
    ]);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("check.json")).unwrap()).unwrap();
    assert_eq!(report["checked"], report["episodes"]);
    let problems = report["problems"].as_object().unwrap();
    let allowed = "reference point off the navigable space";
    assert!(problems.keys().all(|k| k == allowed), "{problems:?}");
    for (split, scenes, out) in [
        ("mp3d_unseen", "scans", "eval-mp3d"),
        ("bench/val_unseen", "bench/scenes", "eval-house"),
    ] {
        sasra(&[
            "eval",
            "--agent",
            "oracle",
            "--split",
            &d(split),
            "--scenes",
            &d(scenes),
            "--out",
            &d(out),
        ]);
    }
    let stats = |out: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join(out).join("stats.json")).unwrap()).unwrap()
    };
    let (mp3d, house) = (stats("eval-mp3d"), stats("eval-house"));
    assert_eq!(mp3d["success"], 1.0, "{mp3d}");
    assert_eq!(mp3d["num_episodes"], house["num_episodes"]);
    // The scan's navigable space comes from its triangles, the house's from its solids: the
    // expert's walks differ by a few cells at most.
    let (a, b) = (
        mp3d["path_length"].as_f64().unwrap(),
        house["path_length"].as_f64().unwrap(),
    );
    assert!(
        (a - b).abs() < 0.05 * b,
        "path length {a} on the scans, {b} on the houses"
    );
}

/// A scan with a `.navmesh` beside it: `data check` measures each episode's geodesic on the
/// shipped navmesh, as habitat-sim does. The navmesh is the one the real Recast built for house
/// 4 (`crates/nav/tests/data`), and the file's distances are the real Detour's on it.
#[test]
fn data_check_measures_geodesics_on_the_shipped_navmesh() {
    use sasra_data::{Dataset, Episode, EpisodeInfo, Goal, Instruction, Vocab};
    let dir = temp_dir("mp3d-navmesh");
    let d = |p: &str| dir.join(p).to_string_lossy().into_owned();
    sasra(&["scene", "gen", "--seed", "4", "--out", &d("house")]);
    let scan = dir.join("scans/mp3d/scan4");
    sasra(&[
        "scene",
        "export",
        &d("house"),
        "--out",
        &scan.to_string_lossy(),
        "--layout",
        "mp3d",
    ]);
    let nav_data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../nav/tests/data");
    std::fs::copy(nav_data.join("house4.navmesh"), scan.join("scan4.navmesh")).unwrap();
    let golden: serde_json::Value =
        serde_json::from_slice(&std::fs::read(nav_data.join("house4.golden.json")).unwrap())
            .unwrap();
    let point = |p: &serde_json::Value| [0, 1, 2].map(|i| p[i].as_f64().unwrap());
    let episodes: Vec<Episode> = golden["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["reached"].as_bool().unwrap())
        .enumerate()
        .map(|(i, p)| Episode {
            episode_id: i as u64 + 1,
            trajectory_id: i as u64 + 1,
            scene_id: "mp3d/scan4/scan4.glb".into(),
            start_position: point(&p["start"]),
            start_rotation: [0.0, 0.0, 0.0, 1.0],
            info: Some(EpisodeInfo {
                geodesic_distance: p["length"].as_f64().unwrap(),
                extra: Default::default(),
            }),
            goals: Some(vec![Goal {
                position: point(&p["end"]),
                radius: 3.0,
            }]),
            instruction: Instruction {
                instruction_text: "walk to the goal".into(),
                instruction_tokens: vec![2, 3, 4, 5],
            },
            reference_path: Some(vec![point(&p["start"]), point(&p["end"])]),
        })
        .collect();
    let n = episodes.len();
    let words = ["<pad>", "<unk>", "walk", "to", "the", "goal"];
    let dataset = Dataset {
        episodes,
        instruction_vocab: Vocab::new(words.iter().map(|w| w.to_string()).collect()).unwrap(),
    };
    std::fs::create_dir_all(dir.join("split")).unwrap();
    sasra_data::write_dataset(&dataset, &dir.join("split/split.json.gz")).unwrap();
    let said = common::sasra_fails_or_passes(&[
        "data",
        "check",
        "--split",
        &d("split"),
        "--scenes",
        &d("scans"),
        "--json",
        &d("check.json"),
    ]);
    assert!(
        said.contains("on the shipped navmeshes (1 scenes)"),
        "{said}"
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("check.json")).unwrap()).unwrap();
    assert_eq!(
        report["navmeshes"],
        serde_json::json!(["mp3d/scan4/scan4.glb"])
    );
    let problems = &report["problems"];
    assert!(
        problems
            .get("navmesh geodesic distance differs from the file's")
            .is_none(),
        "{problems}"
    );
    assert!(
        problems.get("off the shipped navmesh").is_none(),
        "{problems}"
    );
    for e in report["per_episode"].as_array().unwrap() {
        let ours = e["navmesh_geodesic_m"].as_f64().unwrap();
        let file = e["geodesic_file_m"].as_f64().unwrap();
        assert!(
            (ours - file).abs() < 0.01,
            "episode {}: {ours} against {file}",
            e["episode_id"]
        );
    }
    assert_eq!(report["checked"], n);
}
