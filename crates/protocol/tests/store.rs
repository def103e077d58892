//! The feature store: what is committed comes back, a store of another identity is refused
//! naming the field, and damage is an error naming the file.

use sasra_model::{EpisodeData, FrameFeatures};
use sasra_protocol::{FeatureStore, Trajectory};
use serde_json::json;

fn trajectory(episode_id: u64, round: u32, steps: usize) -> Trajectory {
    let (rc, dc, tokens) = (64, 32, 400 * 41);
    Trajectory {
        episode_id,
        round,
        beta: 0.75f32.powi(round as i32),
        data: EpisodeData {
            instruction: vec![3, 4, 5, 0, 0],
            features: FrameFeatures {
                frames: steps,
                rgb_channels: rc,
                depth_channels: dc,
                rgb: (0..steps * rc * 49)
                    .map(|i| (i % 97) as f32 * 0.125)
                    .collect(),
                depth: (0..steps * dc * 16)
                    .map(|i| (i % 13) as f32 * 0.5)
                    .collect(),
            },
            maps: (0..steps * tokens).map(|i| f32::from(i % 7 == 0)).collect(),
            prev_actions: (0..steps).map(|i| (i % 5) as u8).collect(),
            expert_actions: (0..steps).map(|i| (i % 4) as u8).collect(),
            progress: (0..steps).map(|i| i as f32 / steps as f32).collect(),
        },
    }
}

#[test]
fn committed_trajectories_come_back_and_other_identities_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("store.redb");
    let id = json!({"model": {"kind": "sasra", "hidden": 128}, "seed": 0});
    let store = FeatureStore::open(&path, &id).unwrap();
    let batch: Vec<Trajectory> = (0..6)
        .map(|i| trajectory(10 + i, 0, 20 + 9 * i as usize))
        .collect();
    store.put_all(&batch[..4]).unwrap();
    store.put_all(&[trajectory(11, 1, 7)]).unwrap();
    drop(store);

    // Reopened: everything committed is there, in key order, byte-exact where fp16 is exact.
    let store = FeatureStore::open(&path, &id).unwrap();
    let keys = store.keys().unwrap();
    assert_eq!(keys, vec![(0, 10), (0, 11), (0, 12), (0, 13), (1, 11)]);
    let back = store.get_all(&[(0, 13), (1, 11)]).unwrap();
    assert_eq!(back[0], batch[3]);
    assert_eq!(back[1], trajectory(11, 1, 7));
    let stats = store.stats().unwrap();
    assert_eq!(stats.trajectories, 5);
    assert_eq!(stats.steps, 20 + 29 + 38 + 47 + 7);
    // The quick preset's sizes: under 10 KB per step in records, and the file within 25% of
    // the records (redb's pages; whole-record values once doubled it).
    assert!(
        stats.bytes_per_step() < 10_000.0,
        "{}",
        stats.bytes_per_step()
    );
    assert!(
        (stats.file_bytes as f64) < 1.25 * stats.record_bytes as f64 + 2e6,
        "file {} for {} record bytes",
        stats.file_bytes,
        stats.record_bytes
    );
    let err = store.get_all(&[(2, 10)]).unwrap_err().to_string();
    assert!(
        err.contains("round 2, episode 10") && err.contains("missing"),
        "{err}"
    );
    drop(store);

    let other = json!({"model": {"kind": "sasra", "hidden": 512}, "seed": 0});
    let err = FeatureStore::open(&path, &other).unwrap_err().to_string();
    assert!(
        err.contains("store.redb") && err.contains("model.hidden") && err.contains("512"),
        "{err}"
    );

    // Not a database at all.
    let junk = dir.path().join("junk.redb");
    std::fs::write(&junk, vec![0x5a; 100_000]).unwrap();
    let err = FeatureStore::open(&junk, &id).unwrap_err().to_string();
    assert!(err.contains("junk.redb"), "{err}");
}

#[test]
fn a_store_written_before_the_progress_targets_is_refused_with_what_to_do() {
    use redb::{Database, TableDefinition};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("store.redb");
    let id = json!({"model": {"kind": "cma"}, "seed": 0});
    let store = FeatureStore::open(&path, &id).unwrap();
    store.put_all(&[trajectory(1, 0, 3)]).unwrap();
    drop(store);
    // An older build wrote no record version (its records were format 1).
    {
        let db = Database::open(&path).unwrap();
        let w = db.begin_write().unwrap();
        {
            let meta: TableDefinition<&str, &str> = TableDefinition::new("meta");
            let mut meta = w.open_table(meta).unwrap();
            meta.remove("record_version").unwrap();
        }
        w.commit().unwrap();
    }
    let err = FeatureStore::open(&path, &id).unwrap_err().to_string();
    assert!(
        err.contains("store.redb")
            && err.contains("record format 1")
            && err.contains("format 2")
            && err.contains("another --out"),
        "{err}"
    );
}
