//! The writer and our own reader together: what a killed writer leaves, what corruption looks
//! like, and errors that name their file.

use std::path::{Path, PathBuf};

use sasra_events::{
    list_event_files, read_event_file, read_events, Event, EventWriter, EventsError, SummaryValue,
    What, FILE_VERSION,
};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sasra-events-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).expect("clear the scratch directory");
    }
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

fn scalar(wall_time: f64, step: i64, tag: &str, value: f32) -> Event {
    Event {
        wall_time,
        step,
        what: What::Summary(vec![SummaryValue {
            tag: tag.to_string(),
            simple_value: Some(value),
        }]),
    }
}

/// Where each record starts, from the TFRecord length headers alone (u64 LE, then 4 bytes of
/// CRC, the data, 4 bytes of CRC), and the file's length last.
fn record_starts(bytes: &[u8]) -> Vec<usize> {
    let mut starts = vec![0];
    let mut at = 0;
    while at < bytes.len() {
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[at..at + 8]);
        at += 12 + u64::from_le_bytes(len) as usize + 4;
        starts.push(at);
    }
    assert_eq!(at, bytes.len());
    starts
}

/// A file with the file_version event and three scalars; returns its path and the events.
fn three_scalars(dir: &Path) -> (PathBuf, Vec<Event>) {
    let mut writer = EventWriter::create_at(dir, 1_000.0).expect("create");
    writer
        .add_scalar("train/loss", 1, 0.5, 1_001.0)
        .expect("write");
    writer
        .add_scalar("train/lr", 1, 1e-3, 1_001.0)
        .expect("write");
    writer
        .add_scalar("val/spl", 2, 0.25, 1_002.5)
        .expect("write");
    let expected = vec![
        Event {
            wall_time: 1_000.0,
            step: 0,
            what: What::FileVersion(FILE_VERSION.to_string()),
        },
        scalar(1_001.0, 1, "train/loss", 0.5),
        scalar(1_001.0, 1, "train/lr", 1e-3),
        scalar(1_002.5, 2, "val/spl", 0.25),
    ];
    (writer.path().to_path_buf(), expected)
}

#[test]
fn reads_back_what_was_written() {
    let dir = scratch("read-back");
    let (path, expected) = three_scalars(&dir);
    let file = read_event_file(&path).expect("read");
    assert_eq!(file.events, expected);
    assert_eq!(file.truncated_tail_bytes, 0);
    assert!(path
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("events.out.tfevents.0000001000.")));
}

#[test]
fn a_cut_last_record_is_skipped_and_measured() {
    let dir = scratch("cut");
    let (path, expected) = three_scalars(&dir);
    let bytes = std::fs::read(&path).expect("read");
    let starts = record_starts(&bytes);
    assert_eq!(starts.len(), 5, "four records");
    let whole_but_last = starts[3];
    let cut_path = dir.join("events.out.tfevents.cut");
    // Sanity: cutting exactly the last record leaves three whole records.
    std::fs::write(&cut_path, &bytes[..whole_but_last]).expect("write");
    let file = read_event_file(&cut_path).expect("read");
    assert_eq!(file.events, expected[..3]);
    assert_eq!(file.truncated_tail_bytes, 0, "a clean cut between records");
    for cut in whole_but_last + 1..bytes.len() {
        std::fs::write(&cut_path, &bytes[..cut]).expect("write");
        let file = read_event_file(&cut_path).expect("a partial tail is not an error");
        assert_eq!(file.events, expected[..3], "cut at {cut}");
        assert_eq!(file.truncated_tail_bytes, (cut - whole_but_last) as u64);
        assert_eq!(read_events(&cut_path).expect("read").len(), 3);
    }
}

#[test]
fn a_flipped_byte_is_corruption_at_its_record() {
    let dir = scratch("corrupt");
    let (path, _) = three_scalars(&dir);
    let mut bytes = std::fs::read(&path).expect("read");
    // Flip a byte in the second record's data.
    let second = record_starts(&bytes)[1];
    bytes[second + 12 + 3] ^= 0x01;
    std::fs::write(&path, &bytes).expect("write");
    match read_events(&path) {
        Err(EventsError::Corrupt {
            path: named,
            offset,
            problem,
        }) => {
            assert_eq!(named, path);
            assert_eq!(offset, second as u64);
            assert!(problem.contains("checksum"), "{problem}");
        }
        other => panic!("expected a corruption error, got {other:?}"),
    }
    let message = read_events(&path).expect_err("corrupt").to_string();
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(message.contains(&format!("byte {second}")), "{message}");
}

#[test]
fn empty_and_missing_files() {
    let dir = scratch("empty");
    let empty = dir.join("events.out.tfevents.empty");
    std::fs::write(&empty, b"").expect("write");
    assert_eq!(read_events(&empty).expect("read"), Vec::new());
    let missing = dir.join("missing");
    let err = read_events(&missing).expect_err("missing");
    assert!(matches!(&err, EventsError::Read { path, .. } if path == &missing));
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn each_writer_adds_a_file_and_none_is_overwritten() {
    let dir = scratch("files");
    std::fs::write(dir.join("config.json"), b"{}").expect("write");
    let mut paths = Vec::new();
    for _ in 0..3 {
        let writer = EventWriter::create_at(&dir, 1_234.0).expect("create");
        paths.push(writer.path().to_path_buf());
    }
    let later = EventWriter::create_at(&dir, 1_235.0).expect("create");
    paths.push(later.path().to_path_buf());
    let base = paths[0].display().to_string();
    assert_eq!(paths[1].display().to_string(), format!("{base}.1"));
    assert_eq!(paths[2].display().to_string(), format!("{base}.2"));
    assert_eq!(list_event_files(&dir).expect("list"), paths);
    for path in &paths {
        assert_eq!(
            read_events(path).expect("read").len(),
            1,
            "{}",
            path.display()
        );
    }
}

#[test]
fn the_run_directory_is_created() {
    let dir = scratch("nested").join("runs").join("seed-1");
    let mut writer = EventWriter::create(&dir).expect("create with parents");
    writer.add_scalar_now("train/loss", 3, 1.5).expect("write");
    writer.flush().expect("flush");
    let events = read_events(writer.path()).expect("read");
    assert_eq!(events.len(), 2);
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .expect("after 1970")
        .as_secs_f64();
    assert!(
        (events[1].wall_time - now).abs() < 600.0,
        "{}",
        events[1].wall_time
    );
    assert!(events[0].wall_time <= events[1].wall_time);
}

#[test]
fn errors_name_the_directory() {
    let dir = scratch("not-a-dir");
    let file = dir.join("plain-file");
    std::fs::write(&file, b"x").expect("write");
    let err = EventWriter::create(file.join("run")).expect_err("a file is in the way");
    assert!(
        matches!(&err, EventsError::CreateDir { path, .. } if path == &file.join("run")),
        "{err:?}"
    );
    assert!(err.to_string().contains("plain-file"), "{err}");
}
