//! Every kind of bad file gives an error that names the file, the episode and the field, and
//! says what was expected. Files are small hand-written JSON, gzipped into a temp dir.

use std::f64::consts::FRAC_1_SQRT_2;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use sasra_data::{read_dataset, read_ground_truth, validate, write_dataset, DataError};

fn episode(id: u64) -> Value {
    json!({
        "episode_id": id, "trajectory_id": 4, "scene_id": "mp3d/a/a.glb",
        "start_position": [1.0, 0.5, -2.0],
        "start_rotation": [0.0, FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2],
        "info": {"geodesic_distance": 3.5},
        "goals": [{"position": [4.0, 0.5, -2.0], "radius": 3.0}],
        "instruction": {"instruction_text": "Go.", "instruction_tokens": [2, 3, 0, 0]},
        "reference_path": [[1.0, 0.5, -2.0], [4.0, 0.5, -2.0]],
    })
}

fn dataset() -> Value {
    let words = json!(["<pad>", "<unk>", "go", "."]);
    let index = json!({"<pad>": 0, "<unk>": 1, "go": 2, ".": 3});
    json!({
        "episodes": [episode(1), episode(2)],
        "instruction_vocab": {
            "word_list": words, "word2idx_dict": index, "stoi": index, "itos": words,
            "num_vocab": 4, "UNK_INDEX": 1, "PAD_INDEX": 0,
        },
    })
}

fn ground_truth() -> Value {
    let entry = json!({"locations": [[1.0, 0.5, -2.0], [1.25, 0.5, -2.0]], "actions": [2, 1, 0], "forward_steps": 1});
    json!({"1": entry, "2": entry})
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(bytes).unwrap();
    gz.finish().unwrap()
}

/// Writes `bytes` as `bad.json.gz` in a fresh temp dir (kept alive by the returned guard).
fn bad_file(bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json.gz");
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}

fn assert_mentions(err: &DataError, path: &Path, fragments: &[&str]) {
    let message = err.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "no file in: {message}"
    );
    for fragment in fragments {
        assert!(message.contains(fragment), "no {fragment:?} in: {message}");
    }
}

/// Applies `edit` to the good dataset and checks the error `read_dataset` gives.
fn assert_dataset_error(edit: impl FnOnce(&mut Value), fragments: &[&str]) {
    let mut value = dataset();
    edit(&mut value);
    let (_dir, path) = bad_file(&gzip(value.to_string().as_bytes()));
    assert_mentions(&read_dataset(&path).unwrap_err(), &path, fragments);
}

fn assert_gt_error(edit: impl FnOnce(&mut Value), fragments: &[&str]) {
    let mut value = ground_truth();
    edit(&mut value);
    let (_dir, path) = bad_file(&gzip(value.to_string().as_bytes()));
    assert_mentions(&read_ground_truth(&path).unwrap_err(), &path, fragments);
}

#[test]
fn the_good_files_load() {
    let (_dir, path) = bad_file(&gzip(dataset().to_string().as_bytes()));
    assert_eq!(read_dataset(&path).unwrap().episodes.len(), 2);
    let (_dir, path) = bad_file(&gzip(ground_truth().to_string().as_bytes()));
    assert_eq!(read_ground_truth(&path).unwrap().len(), 2);
}

#[test]
fn truncated_gzip() {
    let whole = gzip(dataset().to_string().as_bytes());
    let (_dir, path) = bad_file(&whole[..whole.len() / 2]);
    let err = read_dataset(&path).unwrap_err();
    assert!(matches!(err, DataError::Gzip { .. }), "{err}");
    assert_mentions(&err, &path, &["truncated or corrupt"]);
}

#[test]
fn first_100_bytes_of_a_real_file() {
    let real = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/R2R_VLNCE_v1-3_preprocessed/val_unseen/val_unseen.json.gz");
    let bytes = std::fs::read(&real).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: the real VLN-CE R2R files are expected in ../shared/data beside the repository (CI always has them)",
            real.display()
        )
    });
    let (_dir, path) = bad_file(&bytes[..100]);
    assert!(matches!(
        read_dataset(&path).unwrap_err(),
        DataError::Gzip { .. }
    ));
}

#[test]
fn not_gzip_not_json_wrong_shape() {
    let (_dir, path) = bad_file(dataset().to_string().as_bytes());
    assert_mentions(
        &read_dataset(&path).unwrap_err(),
        &path,
        &["not a gzip file"],
    );
    let (_dir, path) = bad_file(&gzip(b"{\"episodes\": [}"));
    assert_mentions(
        &read_dataset(&path).unwrap_err(),
        &path,
        &["not valid JSON", "line 1"],
    );
    let (_dir, path) = bad_file(&gzip(b"[]"));
    assert_mentions(
        &read_dataset(&path).unwrap_err(),
        &path,
        &["top level", "found an array", "episodes"],
    );
    assert_dataset_error(
        |v| drop(v.as_object_mut().unwrap().remove("instruction_vocab")),
        &["missing key \"instruction_vocab\""],
    );
    assert_dataset_error(|v| v["extra"] = json!(1), &["unknown key \"extra\""]);
    assert_dataset_error(
        |v| v["episodes"] = json!({}),
        &["`episodes` is not an array"],
    );
}

#[test]
fn missing_and_mistyped_fields() {
    assert_dataset_error(
        |v| drop(v["episodes"][1].as_object_mut().unwrap().remove("scene_id")),
        &["episode 2 (index 1)", "missing field `scene_id`"],
    );
    assert_dataset_error(
        |v| v["episodes"][1]["episode_id"] = json!("2"),
        &["episode at index 1", "`episode_id`", "expected u64"],
    );
    assert_dataset_error(
        |v| v["episodes"][1]["goals"][0]["radius"] = json!("3"),
        &["episode 2", "`goals[0].radius`", "expected f64"],
    );
    assert_dataset_error(
        |v| v["episodes"][0]["start_position"] = json!([1.0, 2.0]),
        &["episode 1", "`start_position`", "3"],
    );
    assert_dataset_error(
        |v| v["episodes"][0]["colour"] = json!("red"),
        &["episode 1", "unknown field `colour`"],
    );
    assert_dataset_error(
        |v| v["instruction_vocab"]["num_vocab"] = json!(-1),
        &["instruction_vocab", "`num_vocab`"],
    );
}

#[test]
fn values_that_break_invariants() {
    let cases: [(&str, Value, &[&str]); 6] = [
        (
            "/episodes/1/start_position/0",
            json!(1e30),
            &[
                "episode 2 (index 1)",
                "`start_position[0]`",
                "within ±10000",
            ],
        ),
        (
            "/episodes/1/reference_path/1/2",
            json!(-2e4),
            &["`reference_path[1][2]`"],
        ),
        (
            "/episodes/1/start_rotation",
            json!([0.0, 0.0, 0.0, 0.0]),
            &["`start_rotation`", "unit quaternion"],
        ),
        (
            "/episodes/1/goals/0/radius",
            json!(0.0),
            &["`goals[0].radius`", "positive distance"],
        ),
        (
            "/episodes/1/instruction/instruction_tokens/1",
            json!(99_999),
            &[
                "`instruction.instruction_tokens[1]`",
                "99999",
                "below the vocabulary size 4",
            ],
        ),
        (
            "/episodes/1/info/geodesic_distance",
            json!(-1.0),
            &["`info.geodesic_distance`"],
        ),
    ];
    for (pointer, value, fragments) in cases {
        assert_dataset_error(|v| *v.pointer_mut(pointer).unwrap() = value, fragments);
    }
    assert_dataset_error(
        |v| v["episodes"][1]["episode_id"] = json!(1),
        &["episode 1 (index 1)", "`episode_id`", "index 0"],
    );
    assert_dataset_error(
        |v| v["instruction_vocab"]["num_vocab"] = json!(5),
        &[
            "instruction_vocab",
            "`num_vocab`",
            "expected word_list's length 4",
        ],
    );
}

#[test]
fn bad_ground_truth() {
    assert_gt_error(
        |v| v["2"]["actions"][1] = json!(7),
        &["episode \"2\"", "`actions[1]`", "3 (TURN_RIGHT)"],
    );
    assert_gt_error(
        |v| v["2"]["forward_steps"] = json!(2),
        &["`forward_steps`", "expected 1"],
    );
    assert_gt_error(
        |v| v["2"]["locations"][0][0] = json!(1e30),
        &["`locations[0][0]`"],
    );
    assert_gt_error(
        |v| drop(v["2"].as_object_mut().unwrap().remove("locations")),
        &["episode \"2\"", "missing field `locations`"],
    );
    assert_gt_error(
        |v| v["02"] = json!({}),
        &["episode \"02\"", "expected a decimal integer"],
    );
    assert_gt_error(
        |v| v["abc"] = v["1"].clone(),
        &["episode \"abc\"", "expected a decimal integer"],
    );
    let (_dir, path) = bad_file(&gzip(b"[1]"));
    assert_mentions(
        &read_ground_truth(&path).unwrap_err(),
        &path,
        &["keyed by episode id"],
    );
}

#[test]
fn invalid_dataset_is_not_written() {
    let (dir, path) = bad_file(&gzip(dataset().to_string().as_bytes()));
    let mut dataset = read_dataset(&path).unwrap();
    dataset.episodes[0].goals.as_mut().unwrap()[0].radius = -1.0;
    let message = validate(&dataset).unwrap_err().to_string();
    assert!(
        message.starts_with("(in memory): episode 1 (index 0)"),
        "{message}"
    );
    let target = dir.path().join("out.json.gz");
    assert_mentions(
        &write_dataset(&dataset, &target).unwrap_err(),
        &target,
        &["`goals[0].radius`"],
    );
    assert!(!target.exists() && !dir.path().join("out.json.gz.tmp").exists());
}

#[test]
fn writing_is_deterministic_with_a_bare_gzip_header() {
    let (dir, path) = bad_file(&gzip(dataset().to_string().as_bytes()));
    let dataset = read_dataset(&path).unwrap();
    let (a, b) = (dir.path().join("a.json.gz"), dir.path().join("b.json.gz"));
    write_dataset(&dataset, &a).unwrap();
    write_dataset(&dataset, &b).unwrap();
    let bytes = std::fs::read(&a).unwrap();
    assert_eq!(bytes, std::fs::read(&b).unwrap());
    assert_eq!(bytes[3], 0, "no FNAME or other header flags");
    assert_eq!(bytes[4..8], [0, 0, 0, 0], "mtime 0");
    assert_eq!(read_dataset(&a).unwrap(), dataset);
}
