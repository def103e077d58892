//! The real VLN-CE R2R files in `shared/data` load unchanged, and what we write back is the same
//! JSON. Expected counts come from the data README (computed there with Python), not from us.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

use sasra_data::{read_dataset, read_ground_truth, split_stats, write_dataset, write_ground_truth};

/// The real files' directory; a missing one fails the test (never a silent pass).
fn data_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/R2R_VLNCE_v1-3_preprocessed");
    assert!(
        dir.is_dir(),
        "{} is missing: the real VLN-CE R2R files are expected in ../shared/data beside the repository (CI always has them)",
        dir.display()
    );
    dir
}

fn split_file(dir: &Path, split: &str, suffix: &str) -> PathBuf {
    dir.join(split).join(format!("{split}{suffix}.json.gz"))
}

fn gunzip(path: &Path) -> Vec<u8> {
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_end(&mut out)
        .unwrap();
    out
}

/// Loads each split once: counts, the test split's hidden goals, and the tokeniser's agreement
/// with the stored `instruction_tokens` (habitat's tokeniser reproduces all of them).
#[test]
fn every_split_loads_and_tokenises_as_stored() {
    let dir = data_dir();
    for (split, count) in [
        ("train", 10_819),
        ("val_seen", 778),
        ("val_unseen", 1_839),
        ("test", 3_408),
    ] {
        let start = Instant::now();
        let dataset = read_dataset(&split_file(&dir, split, "")).unwrap();
        eprintln!("{split}: {count} episodes read in {:?}", start.elapsed());
        assert_eq!(dataset.episodes.len(), count, "{split}");
        assert_eq!(dataset.instruction_vocab.num_vocab, 2_504, "{split}");
        let hidden = dataset
            .episodes
            .iter()
            .all(|e| e.goals.is_none() && e.info.is_none() && e.reference_path.is_none());
        assert_eq!(
            hidden,
            split == "test",
            "{split}: goals absent only in test"
        );
        let vocab = &dataset.instruction_vocab;
        let mismatched: Vec<u64> = dataset
            .episodes
            .iter()
            .filter(|e| {
                vocab.tokenize(&e.instruction.instruction_text) != e.instruction.instruction_tokens
            })
            .map(|e| e.episode_id)
            .collect();
        assert!(
            mismatched.is_empty(),
            "{split}: {} of {count} differ, e.g. {:?}",
            mismatched.len(),
            &mismatched[..mismatched.len().min(5)]
        );
    }
}

#[test]
fn val_unseen_matches_the_readme() {
    let dir = data_dir();
    let dataset = read_dataset(&split_file(&dir, "val_unseen", "")).unwrap();
    let n = dataset.episodes.len() as f64;
    let geodesic: f64 = dataset
        .episodes
        .iter()
        .map(|e| e.info.as_ref().unwrap().geodesic_distance)
        .sum();
    let points: usize = dataset
        .episodes
        .iter()
        .map(|e| e.reference_path.as_ref().unwrap().len())
        .sum();
    assert!(
        (geodesic / n - 8.90).abs() < 0.005,
        "mean geodesic {}",
        geodesic / n
    );
    assert!(
        (points as f64 / n - 5.9).abs() < 0.05,
        "mean path points {}",
        points as f64 / n
    );
    let gt = read_ground_truth(&split_file(&dir, "val_unseen", "_gt")).unwrap();
    assert_eq!(gt.len(), 1_839);
    let mut counts = [0usize; 4];
    gt.values()
        .flat_map(|g| &g.actions)
        .for_each(|&a| counts[a as usize] += 1);
    assert_eq!(counts, [1_839, 66_285, 19_656, 17_679]);
    assert!(dataset
        .episodes
        .iter()
        .all(|e| gt.contains_key(&e.episode_id)));

    // `sasra data stats` reports the same figures.
    let s = split_stats(&dataset, Some(&gt));
    assert_eq!((s.episodes, s.scenes), (1_839, 11));
    assert!((s.geodesic_distance_m.unwrap().mean - 8.90).abs() < 0.005);
    assert!((s.reference_path_points.unwrap().mean - 5.9).abs() < 0.05);
    assert!((s.instruction_words.unwrap().mean - 26.6).abs() < 0.05);
    // Counted with Python from the same file: 1,078 distinct token ids other than PAD and
    // UNK; numpy's std of the whitespace word counts, 11.468.
    assert_eq!(s.distinct_words, 1_078);
    assert!((s.instruction_words.unwrap().std - 11.468).abs() < 0.001);
    let a = s.expert_actions.unwrap();
    assert!((a.per_episode.mean - 57.3).abs() < 0.05);
    assert_eq!(
        [a.stop, a.forward, a.left, a.right],
        [1_839, 66_285, 19_656, 17_679]
    );
}

#[test]
fn val_seen_ground_truth_loads() {
    let dir = data_dir();
    assert_eq!(
        read_ground_truth(&split_file(&dir, "val_seen", "_gt"))
            .unwrap()
            .len(),
        778
    );
}

/// The real files were written by `json.dumps`; ours must be the same bytes once decompressed,
/// which proves no field, number digit or key order was lost.
#[test]
fn dataset_round_trip_is_byte_identical() {
    for split in ["val_seen", "val_unseen", "test"] {
        assert_round_trip(split);
    }
}

/// train's 18 MB take about 4 s in the test profile; it passes, but stays out of the fast suite.
#[test]
#[ignore = "slow (about 4 s): cargo test -p sasra-data -- --ignored"]
fn train_round_trip_is_byte_identical() {
    assert_round_trip("train");
}

fn assert_round_trip(split: &str) {
    let dir = data_dir();
    let tmp = tempfile::tempdir().unwrap();
    let original = split_file(&dir, split, "");
    let ours = tmp.path().join(format!("{split}.json.gz"));
    let dataset = read_dataset(&original).unwrap();
    write_dataset(&dataset, &ours).unwrap();
    assert_eq!(read_dataset(&ours).unwrap(), dataset, "{split}");
    let (a, b) = (gunzip(&original), gunzip(&ours));
    assert_eq!(json_value(&a), json_value(&b), "{split}");
    assert!(
        a == b,
        "{split}: decompressed bytes differ: {}",
        first_difference(&a, &b)
    );
}

/// Ground truth keys come back in ascending order, not the file's, so compare as JSON values.
#[test]
fn ground_truth_round_trip_keeps_every_value() {
    let dir = data_dir();
    let tmp = tempfile::tempdir().unwrap();
    let original = split_file(&dir, "val_unseen", "_gt");
    let ours = tmp.path().join("val_unseen_gt.json.gz");
    let gt = read_ground_truth(&original).unwrap();
    write_ground_truth(&gt, &ours).unwrap();
    assert_eq!(read_ground_truth(&ours).unwrap(), gt);
    let (a, b) = (gunzip(&original), gunzip(&ours));
    assert_eq!(json_value(&a), json_value(&b));
    assert_eq!(
        sorted_numbers(&a),
        sorted_numbers(&b),
        "a number changed in a round trip"
    );
}

/// The text around the first byte where `a` and `b` differ.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    let i = a
        .iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    let around = |s: &[u8]| {
        String::from_utf8_lossy(&s[i.saturating_sub(60)..(i + 60).min(s.len())]).into_owned()
    };
    format!("at byte {i}: {:?} vs {:?}", around(a), around(b))
}

fn json_value(bytes: &[u8]) -> serde_json::Value {
    serde_json::from_slice(bytes).unwrap()
}

/// Every number literal in a JSON text, parsed by `std` (exact) rather than by the parser under
/// test, as sorted bit patterns.
fn sorted_numbers(json: &[u8]) -> Vec<u64> {
    let text = std::str::from_utf8(json).unwrap();
    let mut numbers = Vec::new();
    let (mut in_string, mut escaped, mut start) = (false, false, None);
    for (i, c) in text.char_indices() {
        let in_number = !in_string && (c.is_ascii_digit() || "+-.eE".contains(c));
        if let (Some(s), false) = (start, in_number) {
            numbers.push(text[s..i].parse::<f64>().unwrap().to_bits());
            start = None;
        }
        if in_number && start.is_none() {
            start = Some(i);
        }
        if in_string {
            (in_string, escaped) = (escaped || c != '"', !escaped && c == '\\');
        } else {
            in_string = c == '"';
        }
    }
    numbers.sort_unstable();
    numbers
}
