//! The feature store (SPEC section 9): every collected trajectory of a run in one embedded
//! transactional database (redb), keyed by (round, episode id) and cut into chunks. A batch of trajectories is
//! committed in one transaction, so a killed collection keeps what it committed and collects
//! only the rest; the store's identity (what produced its features) is written when it is
//! created and checked on every open.

use redb::{Database, ReadableDatabase, ReadableTable, TableDefinition};
use sasra_model::config::{DEPTH_GRID, RGB_GRID};
use std::path::{Path, PathBuf};

use crate::record::{decode, encode, Trajectory, VERSION};
use crate::ProtocolError;

const META: TableDefinition<&str, &str> = TableDefinition::new("meta");
/// Records cut into chunks: key (round, episode id, chunk index).
const TRAJECTORIES: TableDefinition<(u32, u64, u32), &[u8]> = TableDefinition::new("trajectories");
/// One small entry per trajectory, written in the record's transaction: (steps, record bytes).
/// Listing and sizing the store read this, not the records.
const INDEX: TableDefinition<(u32, u64), (u32, u64)> = TableDefinition::new("index");
const IDENTITY_KEY: &str = "identity";
/// The record format of the store's trajectories ([`crate::record::VERSION`]); absent in
/// stores written before version 2, whose records are version 1.
const RECORD_VERSION_KEY: &str = "record_version";
/// Bytes per chunk: redb gives an entry larger than a page a leaf of its own, rounded up to a
/// power of two pages, so whole records (about 0.5 MB at the quick preset) wasted up to half
/// of their allocation (a 277 MB file for 156 MB of records); chunks just under 32 KiB fill
/// their 32 KiB leaves, and only a trajectory's last chunk is partly empty.
const CHUNK: usize = 32 * 1024 - 256;

/// A trajectory's key: DAgger round (0 = teacher forcing) and episode id.
pub type TrajKey = (u32, u64);

/// A trajectory's steps and record bytes, as the index keeps them.
type IndexEntry = (u32, u64);

/// Sizes of a store.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StoreStats {
    pub trajectories: usize,
    pub steps: usize,
    /// Bytes of the records (the database file is larger by its pages and free space).
    pub record_bytes: u64,
    /// Size of the database file.
    pub file_bytes: u64,
}

impl StoreStats {
    /// Record bytes per stored step.
    pub fn bytes_per_step(&self) -> f64 {
        self.record_bytes as f64 / self.steps.max(1) as f64
    }
}

/// An open feature store.
pub struct FeatureStore {
    db: Database,
    path: PathBuf,
}

impl std::fmt::Debug for FeatureStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FeatureStore")
            .field("path", &self.path)
            .finish()
    }
}

impl FeatureStore {
    /// Opens the store at `path`, creating it with `identity` if it does not exist. An existing
    /// store must have been made with the same identity: the error names the first field that
    /// differs, with both values.
    ///
    /// # Errors
    /// [`ProtocolError::Store`] for a file that is not a readable store (damaged, truncated,
    /// another program's), [`ProtocolError::Mismatch`] for another identity.
    pub fn open(path: &Path, identity: &serde_json::Value) -> Result<FeatureStore, ProtocolError> {
        let fail = |e: redb::Error| store_error(path, e);
        let db = if path.exists() {
            // Every page's checksum is verified before anything is read: a file altered since
            // redb wrote it fails to open (a plain open may panic on a damaged page).
            Database::builder()
                .set_check_integrity_on_open(true)
                .open(path)
                .map_err(|e| fail(e.into()))?
        } else {
            Database::create(path).map_err(|e| fail(e.into()))?
        };
        let store = FeatureStore {
            db,
            path: path.to_path_buf(),
        };
        match store.stored_meta()? {
            Some((stored, record_version)) => {
                store.check_record_version(&record_version)?;
                crate::config::check_same(path, "feature store", &stored, identity)?;
            }
            None => {
                let text = serde_json::to_string(identity).map_err(|e| ProtocolError::Store {
                    path: path.to_path_buf(),
                    problem: e.to_string(),
                })?;
                let w = store.db.begin_write().map_err(|e| fail(e.into()))?;
                {
                    let mut meta = w.open_table(META).map_err(|e| fail(e.into()))?;
                    meta.insert(IDENTITY_KEY, text.as_str())
                        .map_err(|e| fail(e.into()))?;
                    meta.insert(RECORD_VERSION_KEY, VERSION.to_string().as_str())
                        .map_err(|e| fail(e.into()))?;
                    w.open_table(TRAJECTORIES).map_err(|e| fail(e.into()))?;
                    w.open_table(INDEX).map_err(|e| fail(e.into()))?;
                }
                w.commit().map_err(|e| fail(e.into()))?;
            }
        }
        Ok(store)
    }

    /// Opens a store that must already exist, to read from (another run's, say), with the
    /// identity it was made with; never creates a file.
    ///
    /// # Errors
    /// [`ProtocolError::Store`] for a missing, unreadable or damaged file, a store of another
    /// record format, or a store in use by a running process (redb locks the file).
    pub fn open_existing(path: &Path) -> Result<(FeatureStore, serde_json::Value), ProtocolError> {
        if !path.is_file() {
            return Err(ProtocolError::Store {
                path: path.to_path_buf(),
                problem: "no such file (expected a run's store.redb)".into(),
            });
        }
        let db = Database::builder()
            .set_check_integrity_on_open(true)
            .open(path)
            .map_err(|e| store_error(path, e.into()))?;
        let store = FeatureStore {
            db,
            path: path.to_path_buf(),
        };
        let Some((identity, record_version)) = store.stored_meta()? else {
            return Err(ProtocolError::Store {
                path: path.to_path_buf(),
                problem: "holds no identity: not a feature store".into(),
            });
        };
        store.check_record_version(&record_version)?;
        Ok((store, identity))
    }

    /// Copies the trajectories of `keys` that `src` holds and this store does not, as `src`
    /// stores them (no decoding), `per_commit` trajectories to a transaction; `progress` gets
    /// the count copied so far after each commit. Returns how many were copied.
    ///
    /// # Errors
    /// An unreadable `src` or a failed write (what was committed stays).
    pub fn copy_from(
        &self,
        src: &FeatureStore,
        keys: &[TrajKey],
        per_commit: usize,
        mut progress: impl FnMut(usize),
    ) -> Result<usize, ProtocolError> {
        let here: std::collections::BTreeSet<TrajKey> = self.keys()?.into_iter().collect();
        let there: std::collections::BTreeMap<TrajKey, IndexEntry> =
            src.index()?.into_iter().collect();
        let todo: Vec<(TrajKey, IndexEntry)> = keys
            .iter()
            .filter(|k| !here.contains(k))
            .filter_map(|k| there.get(k).map(|e| (*k, *e)))
            .collect();
        let (read_fail, write_fail) = (
            |e: redb::Error| store_error(&src.path, e),
            |e: redb::Error| store_error(&self.path, e),
        );
        let r = src.db.begin_read().map_err(|e| read_fail(e.into()))?;
        let from = r
            .open_table(TRAJECTORIES)
            .map_err(|e| read_fail(e.into()))?;
        let mut copied = 0;
        for batch in todo.chunks(per_commit.max(1)) {
            let w = self.db.begin_write().map_err(|e| write_fail(e.into()))?;
            {
                let mut table = w
                    .open_table(TRAJECTORIES)
                    .map_err(|e| write_fail(e.into()))?;
                let mut index = w.open_table(INDEX).map_err(|e| write_fail(e.into()))?;
                for &((round, episode), entry) in batch {
                    let chunks = from
                        .range((round, episode, 0)..=(round, episode, u32::MAX))
                        .map_err(|e| read_fail(e.into()))?;
                    for chunk in chunks {
                        let (k, v) = chunk.map_err(|e| read_fail(e.into()))?;
                        table
                            .insert(k.value(), v.value())
                            .map_err(|e| write_fail(e.into()))?;
                    }
                    index
                        .insert((round, episode), entry)
                        .map_err(|e| write_fail(e.into()))?;
                }
            }
            w.commit().map_err(|e| write_fail(e.into()))?;
            copied += batch.len();
            progress(copied);
        }
        Ok(copied)
    }

    /// Refuses a store whose records are in format `found`, not this build's.
    fn check_record_version(&self, found: &str) -> Result<(), ProtocolError> {
        if found == VERSION.to_string() {
            return Ok(());
        }
        Err(ProtocolError::Store {
            path: self.path.clone(),
            problem: format!(
                "written by an older build in record format {found}; this build reads format \
                 {VERSION} (format 2 added the per-step progress targets of the progress \
                 monitor). Its trajectories cannot be read: train again with another --out"
            ),
        })
    }

    /// The identity and the record format the meta table holds (format "1" where it names
    /// none: stores written before format 2), in one read; `None` for a new file.
    fn stored_meta(&self) -> Result<Option<(serde_json::Value, String)>, ProtocolError> {
        let fail = |e: redb::Error| store_error(&self.path, e);
        let r = self.db.begin_read().map_err(|e| fail(e.into()))?;
        let meta = match r.open_table(META) {
            Ok(t) => t,
            Err(redb::TableError::TableDoesNotExist(_)) => return Ok(None),
            Err(e) => return Err(fail(e.into())),
        };
        let Some(text) = meta.get(IDENTITY_KEY).map_err(|e| fail(e.into()))? else {
            return Ok(None);
        };
        let identity = serde_json::from_str(text.value()).map_err(|e| ProtocolError::Store {
            path: self.path.clone(),
            problem: format!("identity: {e}"),
        })?;
        let version = match meta.get(RECORD_VERSION_KEY).map_err(|e| fail(e.into()))? {
            Some(v) => v.value().to_owned(),
            None => "1".to_owned(),
        };
        Ok(Some((identity, version)))
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every key, in order.
    ///
    /// # Errors
    /// An unreadable store.
    pub fn keys(&self) -> Result<Vec<TrajKey>, ProtocolError> {
        Ok(self.index()?.into_iter().map(|(k, _)| k).collect())
    }

    /// Every key with its (steps, record bytes), in key order.
    fn index(&self) -> Result<Vec<(TrajKey, IndexEntry)>, ProtocolError> {
        let fail = |e: redb::Error| store_error(&self.path, e);
        let r = self.db.begin_read().map_err(|e| fail(e.into()))?;
        let t = r.open_table(INDEX).map_err(|e| fail(e.into()))?;
        let mut entries = Vec::new();
        for entry in t.iter().map_err(|e| fail(e.into()))? {
            let (k, v) = entry.map_err(|e| fail(e.into()))?;
            entries.push((k.value(), v.value()));
        }
        Ok(entries)
    }

    /// Writes `items` in one transaction: all of them are committed, or none.
    ///
    /// # Errors
    /// A record that cannot be encoded, or a failed write (a full disk, say: nothing of this
    /// batch is kept, and the next run writes it again).
    pub fn put_all(&self, items: &[Trajectory]) -> Result<(), ProtocolError> {
        let fail = |e: redb::Error| store_error(&self.path, e);
        let encoded = items
            .iter()
            .map(|t| {
                encode(t).map_err(|e| ProtocolError::Store {
                    path: self.path.clone(),
                    problem: e.to_string(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let w = self.db.begin_write().map_err(|e| fail(e.into()))?;
        {
            let mut table = w.open_table(TRAJECTORIES).map_err(|e| fail(e.into()))?;
            let mut index = w.open_table(INDEX).map_err(|e| fail(e.into()))?;
            for (t, bytes) in items.iter().zip(&encoded) {
                let steps = t.data.steps() as u32;
                index
                    .insert((t.round, t.episode_id), (steps, bytes.len() as u64))
                    .map_err(|e| fail(e.into()))?;
                for (i, chunk) in bytes.chunks(CHUNK).enumerate() {
                    table
                        .insert((t.round, t.episode_id, i as u32), chunk)
                        .map_err(|e| fail(e.into()))?;
                }
            }
        }
        w.commit().map_err(|e| fail(e.into()))
    }

    /// The trajectories at `keys`, in that order.
    ///
    /// # Errors
    /// A missing key or a damaged record, naming the file and the key.
    pub fn get_all(&self, keys: &[TrajKey]) -> Result<Vec<Trajectory>, ProtocolError> {
        let fail = |e: redb::Error| store_error(&self.path, e);
        let r = self.db.begin_read().map_err(|e| fail(e.into()))?;
        let t = r.open_table(TRAJECTORIES).map_err(|e| fail(e.into()))?;
        keys.iter()
            .map(|&key| {
                let damaged = |problem: String| ProtocolError::Store {
                    path: self.path.clone(),
                    problem: format!("trajectory (round {}, episode {}): {problem}", key.0, key.1),
                };
                let mut bytes = Vec::new();
                for entry in t
                    .range((key.0, key.1, 0)..=(key.0, key.1, u32::MAX))
                    .map_err(|e| fail(e.into()))?
                {
                    let (_, v) = entry.map_err(|e| fail(e.into()))?;
                    bytes.extend_from_slice(v.value());
                }
                if bytes.is_empty() {
                    return Err(damaged("missing".into()));
                }
                decode(&bytes, RGB_GRID, DEPTH_GRID).map_err(|e| damaged(e.to_string()))
            })
            .collect()
    }

    /// Counts and sizes, from the index.
    ///
    /// # Errors
    /// An unreadable store.
    pub fn stats(&self) -> Result<StoreStats, ProtocolError> {
        let index = self.index()?;
        Ok(StoreStats {
            trajectories: index.len(),
            steps: index.iter().map(|(_, (steps, _))| *steps as usize).sum(),
            record_bytes: index.iter().map(|(_, (_, bytes))| bytes).sum(),
            file_bytes: std::fs::metadata(&self.path).map_or(0, |m| m.len()),
        })
    }
}

fn store_error(path: &Path, e: redb::Error) -> ProtocolError {
    ProtocolError::Store {
        path: path.to_path_buf(),
        problem: e.to_string(),
    }
}
