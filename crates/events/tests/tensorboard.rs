//! The writer checked by an independent reader: the real `tensorboard` Python package, through
//! `tools/read_tfevents.py` (TensorBoard's own TFRecord reader, its protobuf classes, and both
//! of its event accumulators).
//!
//! Needs `python3 -m pip install tensorboard` (no TensorFlow). Without it these tests print
//! that they were skipped and why, so that `cargo test` passes on a fresh machine; with
//! `SASRA_REQUIRE_TENSORBOARD=1` (which `.ci/run` sets, after installing it) they fail instead.
//! `SASRA_PYTHON` picks the interpreter (default `python3`).

use std::path::{Path, PathBuf};
use std::process::Command;

use sasra_events::{crc32c, list_event_files, masked_crc32c, read_events, EventWriter, What};
use serde_json::Value;

const TOOL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tools/read_tfevents.py");

fn python() -> String {
    std::env::var("SASRA_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

/// Whether TensorBoard can be used; panics with what to install when it is required.
fn tensorboard_available() -> bool {
    let python = python();
    let probe = Command::new(&python)
        .args(["-c", "import tensorboard"])
        .output();
    let problem = match probe {
        Ok(out) if out.status.success() => return true,
        Ok(out) => String::from_utf8_lossy(&out.stderr)
            .lines()
            .rfind(|line| !line.trim().is_empty())
            .unwrap_or("no message")
            .trim()
            .to_string(),
        Err(err) => format!("cannot run `{python}`: {err}"),
    };
    if std::env::var("SASRA_REQUIRE_TENSORBOARD").as_deref() != Ok("1") {
        eprintln!(
            "skipped: `{python} -c 'import tensorboard'` fails ({problem}); \
             `{python} -m pip install tensorboard` to run it, SASRA_REQUIRE_TENSORBOARD=1 to require it"
        );
        return false;
    }
    panic!(
        "these tests read the event files with the real TensorBoard, which `{python}` cannot \
         import ({problem}).\nInstall it with `{python} -m pip install tensorboard` (or point \
         SASRA_PYTHON at an interpreter that has it); SASRA_REQUIRE_TENSORBOARD=1 makes it required."
    );
}

fn run_tool(args: &[&str]) -> Value {
    let out = Command::new(python())
        .arg(TOOL)
        .args(args)
        .output()
        .expect("run tools/read_tfevents.py");
    assert!(
        out.status.success(),
        "tools/read_tfevents.py {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the tool prints JSON")
}

/// An empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sasra-events-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).expect("clear the scratch directory");
    }
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

/// One scalar as the test expects TensorBoard to read it back.
#[derive(Debug, Clone, PartialEq)]
struct Point {
    tag: String,
    step: i64,
    value_bits: u32,
    wall_time_bits: u64,
}

fn point(tag: &str, step: i64, value: f32, wall_time: f64) -> Point {
    Point {
        tag: tag.to_string(),
        step,
        value_bits: value.to_bits(),
        wall_time_bits: wall_time.to_bits(),
    }
}

fn write_all(writer: &mut EventWriter, points: &[Point]) {
    for p in points {
        writer
            .add_scalar(
                &p.tag,
                p.step,
                f32::from_bits(p.value_bits),
                f64::from_bits(p.wall_time_bits),
            )
            .expect("write a scalar");
    }
}

/// A first run and its resumption, as a training run writes them: loss and learning rate per
/// iteration, validation measures now and then, stage throughput; awkward values included.
fn run_points(start: f64) -> (Vec<Point>, Vec<Point>) {
    let mut first = Vec::new();
    for step in 0..12_i64 {
        let t = start + 0.125 * step as f64;
        first.push(point("train/loss", step, 2.0 / (1.0 + step as f32), t));
        first.push(point(
            "train/lr",
            step,
            2.5e-4 * 0.9_f32.powi(step as i32),
            t,
        ));
    }
    for (step, success, spl, ndtw, ne) in
        [(5, 0.25, 0.2, 0.41, 7.5), (10, 0.375, 0.3125, 0.52, 6.0)]
    {
        let t = start + 10.0 + step as f64;
        first.push(point("val/success", step, success, t));
        first.push(point("val/spl", step, spl, t));
        first.push(point("val/ndtw", step, ndtw, t));
        first.push(point("val/distance_to_goal", step, ne, t));
    }
    first.push(point("throughput/render_fps", 11, 1234.5, start + 30.0));
    first.push(point(
        "throughput/train_steps_per_s",
        11,
        3.25,
        start + 30.0,
    ));
    // The values a loss can take when things go wrong, and the float edges.
    let mut second = vec![
        point("train/loss", 12, f32::NAN, start + 100.0),
        point("train/loss", 13, f32::INFINITY, start + 100.5),
        point("train/loss", 14, f32::NEG_INFINITY, start + 101.0),
        point("train/loss", 15, -0.0, start + 101.5),
        point("train/loss", 16, f32::MIN_POSITIVE, start + 102.0),
        point("train/loss", 17, f32::from_bits(1), start + 102.5),
        point("train/loss", 18, f32::MAX, start + 103.0),
        point("train/loss", 1 << 40, -3.5, start + 103.5),
        // A step that goes back, as after resuming from an earlier checkpoint.
        point("train/lr", 6, 1e-4, start + 104.0),
        point("val/ndtw ünïcode", 20, 0.5, start + 105.0),
    ];
    second.push(point("throughput/render_fps", 20, 999.0, 0.0));
    (first, second)
}

fn u64_of(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a u64: {v}"))
}

fn i64_of(v: &Value) -> i64 {
    v.as_i64().unwrap_or_else(|| panic!("not an i64: {v}"))
}

/// The scalars of one file as TensorBoard's record reader and protobuf classes see them,
/// after checking the file_version event and that every record is canonical protobuf.
fn file_points(file: &Value, wall_time: f64) -> Vec<Point> {
    assert_eq!(
        file["error"],
        Value::Null,
        "TensorBoard's reader stopped early: {file}"
    );
    let records = file["records"].as_array().expect("records");
    let first = &records[0];
    assert_eq!(first["what"], "file_version");
    assert_eq!(first["file_version"], "brain.Event:2");
    assert_eq!(i64_of(&first["step"]), 0);
    assert_eq!(u64_of(&first["wall_time_bits"]), wall_time.to_bits());
    let mut points = Vec::new();
    for record in records {
        assert_eq!(
            record["record_hex"], record["canonical_hex"],
            "our bytes differ from protobuf's own serialization of the same event"
        );
        if record["what"] == "file_version" {
            continue;
        }
        assert_eq!(record["what"], "summary");
        let values = record["values"].as_array().expect("values");
        assert_eq!(values.len(), 1);
        assert_eq!(values[0]["kind"], "simple_value");
        points.push(Point {
            tag: values[0]["tag"].as_str().expect("tag").to_string(),
            step: i64_of(&record["step"]),
            value_bits: u64_of(&values[0]["simple_value_bits"]) as u32,
            wall_time_bits: u64_of(&record["wall_time_bits"]),
        });
    }
    points
}

/// The accumulator's `tag -> [points]` flattened back into per-tag lists of `Point`s.
fn accumulated(map: &Value, tags: &[String]) -> Vec<Vec<Point>> {
    let map = map.as_object().expect("tag map");
    let mut keys: Vec<&String> = map.keys().collect();
    keys.sort();
    let mut expected_tags: Vec<&String> = tags.iter().collect();
    expected_tags.sort();
    assert_eq!(keys, expected_tags, "TensorBoard found other tags");
    tags.iter()
        .map(|tag| {
            map[tag]
                .as_array()
                .expect("points")
                .iter()
                .map(|p| Point {
                    tag: tag.clone(),
                    step: i64_of(&p["step"]),
                    value_bits: u64_of(&p["value_bits"]) as u32,
                    wall_time_bits: u64_of(&p["wall_time_bits"]),
                })
                .collect()
        })
        .collect()
}

fn by_tag(points: &[Point], tags: &[String]) -> Vec<Vec<Point>> {
    tags.iter()
        .map(|tag| points.iter().filter(|p| &p.tag == tag).cloned().collect())
        .collect()
}

#[test]
fn tensorboard_reads_every_scalar_of_a_resumed_run() {
    if !tensorboard_available() {
        return;
    }
    let dir = scratch("tensorboard-run");
    let start = 1_700_000_000.25;
    let (first, second) = run_points(start);

    let mut writer = EventWriter::create_at(&dir, start).expect("open the first file");
    write_all(&mut writer, &first);
    writer.flush().expect("flush");
    drop(writer);
    // The resumed run: a new file, and a third one opened in the same second, which must not
    // overwrite the second.
    let resumed_at = start + 99.5;
    let mut resumed = EventWriter::create_at(&dir, resumed_at).expect("open the second file");
    let mut same_second = EventWriter::create_at(&dir, resumed_at).expect("open the third file");
    write_all(&mut resumed, &second[..5]);
    write_all(&mut same_second, &second[5..]);
    let name = |w: &EventWriter| {
        w.path()
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
    };
    assert_eq!(name(&same_second), name(&resumed).map(|n| format!("{n}.1")));
    let files = list_event_files(&dir).expect("list");
    assert_eq!(files.len(), 3);

    // A copy of the first file cut inside its last record, as a killed writer leaves it.
    let cut_dir = scratch("tensorboard-cut");
    let bytes = std::fs::read(&files[0]).expect("read the first file");
    let cut = cut_dir.join(files[0].file_name().expect("name"));
    std::fs::write(&cut, &bytes[..bytes.len() - 7]).expect("write the cut copy");

    let out = run_tool(&[
        "events",
        dir.to_str().expect("utf-8 path"),
        cut.to_str().expect("utf-8 path"),
    ]);
    let run = &out[0];
    let tb_files = run["files"].as_array().expect("files");
    let names: Vec<String> = tb_files
        .iter()
        .map(|f| f["path"].as_str().expect("path").to_string())
        .collect();
    let ours: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    assert_eq!(names, ours, "TensorBoard reads the files in the same order");

    // Record by record, file by file: exactly what was written.
    assert_eq!(file_points(&tb_files[0], start), first);
    assert_eq!(file_points(&tb_files[1], resumed_at), second[..5]);
    assert_eq!(file_points(&tb_files[2], resumed_at), second[5..]);

    // What TensorBoard loads for the run directory: every point of every tag, in file order
    // (nothing purged: "brain.Event:2" files purge only on a SessionLog START).
    let all: Vec<Point> = first.iter().chain(&second).cloned().collect();
    let mut tags: Vec<String> = all.iter().map(|p| p.tag.clone()).collect();
    tags.sort();
    tags.dedup();
    assert_eq!(accumulated(&run["accumulator"], &tags), by_tag(&all, &tags));

    // The plugin accumulator (the loader behind TensorBoard's scalars dashboard) migrates each
    // simple_value into a float32 scalar tensor of the "scalars" plugin.
    let plugin = run["plugin_accumulator"].as_object().expect("plugin map");
    let mut flattened = serde_json::Map::new();
    for (tag, entry) in plugin {
        assert_eq!(entry["plugin_name"], "scalars", "tag {tag}");
        for p in entry["points"].as_array().expect("points") {
            assert_eq!(p["dtype"], "float32");
            assert_eq!(p["shape"], serde_json::json!([]));
        }
        flattened.insert(tag.clone(), entry["points"].clone());
    }
    assert_eq!(
        accumulated(&Value::Object(flattened), &tags),
        by_tag(&all, &tags)
    );

    // The cut copy: TensorBoard keeps every whole record, reports the partial one, and loads the
    // rest without complaint; so does our reader.
    let cut_run = &out[1];
    let cut_file = &cut_run["files"][0];
    let error = cut_file["error"].as_str().expect("a truncation error");
    assert!(error.contains("truncated"), "{error}");
    let kept = cut_file["records"].as_array().expect("records").len();
    assert_eq!(
        kept,
        first.len(),
        "all but the cut record, file_version included"
    );
    let tb_cut_values: usize = cut_run["accumulator"]
        .as_object()
        .expect("tag map")
        .values()
        .map(|points| points.as_array().map_or(0, Vec::len))
        .sum();
    assert_eq!(tb_cut_values, first.len() - 1);
    let ours_cut = read_events(&cut).expect("our reader skips the partial record");
    assert_eq!(ours_cut.len(), kept);

    // And our own reader agrees with TensorBoard on the whole files.
    let mut ours_all = Vec::new();
    for file in &files {
        for event in read_events(file).expect("read back") {
            if let What::Summary(values) = event.what {
                for value in values {
                    let simple = value.simple_value.expect("a scalar");
                    ours_all.push(point(&value.tag, event.step, simple, event.wall_time));
                }
            }
        }
    }
    assert_eq!(ours_all, all);
}

#[test]
fn crc_matches_tensorboards() {
    if !tensorboard_available() {
        return;
    }
    let inputs: Vec<Vec<u8>> = vec![
        b"123456789".to_vec(),
        Vec::new(),
        vec![0; 32],
        (0..=255).collect(),
        8u64.to_le_bytes().to_vec(),
        "brain.Event:2 ünïcode".as_bytes().to_vec(),
    ];
    let hexes: Vec<String> = inputs
        .iter()
        .map(|bytes| bytes.iter().map(|b| format!("{b:02x}")).collect())
        .collect();
    let mut args = vec!["crc"];
    args.extend(hexes.iter().map(String::as_str));
    let out = run_tool(&args);
    let out = out.as_array().expect("a list");
    assert_eq!(out.len(), inputs.len());
    for (bytes, theirs) in inputs.iter().zip(out) {
        assert_eq!(
            u64::from(crc32c(bytes)),
            u64_of(&theirs["crc32c"]),
            "{theirs}"
        );
        assert_eq!(
            u64::from(masked_crc32c(bytes)),
            u64_of(&theirs["masked"]),
            "{theirs}"
        );
    }
    assert_eq!(u64_of(&out[0]["crc32c"]), 0xE306_9283);
}
