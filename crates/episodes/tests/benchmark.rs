//! The tiny benchmark end to end: generated once per test binary, then read back with the
//! VLN-CE readers and checked against what the spec promises.

use sasra_data::{read_dataset, read_ground_truth, Dataset, GroundTruthMap, UNK_INDEX};
use sasra_episodes::{generate_benchmark, BenchmarkSummary, Preset, PresetConfig, SPLITS};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const SEED: u64 = 11;

struct Generated {
    _dir: tempfile::TempDir,
    root: PathBuf,
    summary: BenchmarkSummary,
}

fn tiny() -> &'static Generated {
    static ONCE: OnceLock<Generated> = OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let summary = generate_benchmark(&Preset::Tiny.config(), SEED, &root, &|_, _, _| {})
            .expect("the tiny preset generates");
        Generated {
            _dir: dir,
            root,
            summary,
        }
    })
}

fn split(name: &str) -> (Dataset, GroundTruthMap) {
    let dir = tiny().root.join(name);
    let dataset = read_dataset(&dir.join(format!("{name}.json.gz"))).unwrap();
    let gt = read_ground_truth(&dir.join(format!("{name}_gt.json.gz"))).unwrap();
    (dataset, gt)
}

fn files(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(root).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

fn scenes(d: &Dataset) -> BTreeSet<String> {
    d.episodes.iter().map(|e| e.scene_id.clone()).collect()
}

#[test]
fn same_seed_same_bytes_on_one_thread() {
    let dir = tempfile::tempdir().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| generate_benchmark(&Preset::Tiny.config(), SEED, dir.path(), &|_, _, _| {}))
        .unwrap();
    let (a, b) = (files(&tiny().root), files(dir.path()));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (path, bytes) in &a {
        assert!(bytes == &b[path], "{} differs between runs", path.display());
    }
}

#[test]
fn splits_load_back_with_the_sizes_asked_for() {
    let cfg: PresetConfig = Preset::Tiny.config();
    let wanted = [
        cfg.train_episodes,
        cfg.val_seen_episodes,
        cfg.val_unseen_episodes,
    ];
    for (name, n) in SPLITS.iter().zip(wanted) {
        let (d, gt) = split(name);
        assert_eq!(d.episodes.len(), n, "{name}");
        let ids: Vec<u64> = d.episodes.iter().map(|e| e.episode_id).collect();
        assert_eq!(ids, (1..=n as u64).collect::<Vec<_>>(), "{name}");
        assert_eq!(gt.keys().copied().collect::<Vec<_>>(), ids, "{name}");
        let mut per_path = BTreeMap::new();
        for e in &d.episodes {
            *per_path.entry(e.trajectory_id).or_insert(0) += 1;
            let file = tiny().root.join("scenes").join(&e.scene_id);
            assert!(file.is_file(), "{}", file.display());
        }
        assert!(per_path.values().all(|c| *c <= cfg.instructions_per_path));
    }
    assert_eq!(tiny().summary.splits.len(), 3);
}

#[test]
fn val_unseen_scenes_are_unseen_and_val_seen_paths_are_new() {
    let (train, _) = split("train");
    let (seen, _) = split("val_seen");
    let (unseen, _) = split("val_unseen");
    assert!(scenes(&train).is_disjoint(&scenes(&unseen)));
    assert!(scenes(&seen).is_subset(&scenes(&train)));
    assert_eq!(scenes(&train).len(), Preset::Tiny.config().train_houses);
    let key = |e: &sasra_data::Episode| format!("{:?}", (&e.start_position, &e.goals));
    let train_paths: BTreeSet<String> = train.episodes.iter().map(key).collect();
    assert!(seen.episodes.iter().all(|e| !train_paths.contains(&key(e))));
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn episodes_are_well_formed() {
    let cfg = Preset::Tiny.config();
    for name in SPLITS {
        let (d, gt) = split(name);
        for e in &d.episodes {
            let goal = e.goals.as_ref().unwrap()[0].position;
            let truth = &gt[&e.episode_id];
            assert_eq!(truth.locations[0], e.start_position, "{}", e.episode_id);
            assert!(dist(*truth.locations.last().unwrap(), goal) < 0.5);
            assert_eq!(truth.actions.last(), Some(&0));
            let g = e.info.as_ref().unwrap().geodesic_distance;
            let (lo, hi) = (f64::from(cfg.min_geodesic_m), f64::from(cfg.max_geodesic_m));
            assert!((lo..=hi).contains(&g), "geodesic {g}");
            assert!(g + 1e-3 >= dist(e.start_position, goal));
            let r = e.reference_path.as_ref().unwrap();
            assert!(r.len() >= 2);
            assert_eq!(r[0], e.start_position);
            assert_eq!(*r.last().unwrap(), goal);
            let q = e.start_rotation;
            assert!(q[0] == 0.0 && q[2] == 0.0 && (q[1].hypot(q[3]) - 1.0).abs() < 1e-5);
            let tokens = &e.instruction.instruction_tokens;
            assert_eq!(tokens.len(), 200);
            assert!(
                !tokens.contains(&UNK_INDEX),
                "{}",
                e.instruction.instruction_text
            );
        }
    }
}

#[test]
fn paths_get_different_instructions_of_r2r_length() {
    let mut words = 0;
    let mut episodes = 0;
    let (mut paths, mut distinct) = (0, 0);
    for name in SPLITS {
        let (d, _) = split(name);
        let mut texts: BTreeMap<u64, BTreeSet<&str>> = BTreeMap::new();
        for e in &d.episodes {
            let text = e.instruction.instruction_text.as_str();
            texts.entry(e.trajectory_id).or_default().insert(text);
            words += text.split_whitespace().count();
            episodes += 1;
        }
        paths += texts.len();
        distinct += texts.values().filter(|t| t.len() == 3).count();
    }
    assert!(distinct * 10 >= paths * 8, "{distinct} of {paths} paths");
    let mean = words as f64 / episodes as f64;
    assert!((18.0..=35.0).contains(&mean), "mean words {mean}");
}

/// Times the paper preset: `cargo test --release -p sasra-episodes -- --ignored --nocapture`.
#[test]
#[ignore]
fn paper_preset_generates() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let summary =
        generate_benchmark(&Preset::Paper.config(), 0, dir.path(), &|_, _, _| {}).unwrap();
    eprintln!("paper preset in {:.1} s", started.elapsed().as_secs_f64());
    for s in &summary.splits {
        eprintln!("{s:?}");
    }
    assert_eq!(summary.splits[0].episodes, 10_819);
    assert_eq!(summary.splits[1].episodes, 778);
    assert_eq!(summary.splits[2].episodes, 1_839);
}
