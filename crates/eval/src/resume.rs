//! Resuming a killed evaluation: every finished episode is appended, flushed, as one line of
//! `episodes.partial.jsonl`; a rerun with the same options (checked against `eval_config.json`)
//! keeps those lines, drops a half-written last line, and runs only the rest.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use sasra_env::EnvConfig;
use sasra_metrics::MetricsConfig;

use crate::output::{write_atomic, EpisodeLine, PredictionStep};
use crate::{EvalError, Shard};

/// The journal of finished episodes, in the order they finished.
pub const PARTIAL_FILE: &str = "episodes.partial.jsonl";
/// The options a run's outputs belong to.
pub const CONFIG_FILE: &str = "eval_config.json";

/// What makes two runs the same run: a journal is only resumed under the same fingerprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fingerprint {
    /// The split file, as given.
    pub split_file: PathBuf,
    /// The ground-truth file, as given or derived from the split.
    pub gt_file: PathBuf,
    /// FNV-1a of the split file's bytes (16 hex digits): a split regenerated at the same path
    /// is another split. Empty in journals written before it was recorded.
    #[serde(default)]
    pub split_fnv1a: String,
    /// FNV-1a of the ground-truth file's bytes.
    #[serde(default)]
    pub gt_fnv1a: String,
    /// The agent's [`crate::AgentFactory::identity`]: a built-in agent's name, a learned
    /// agent's name and checkpoint.
    pub agent: serde_json::Value,
    pub seed: u64,
    /// The task contract the episodes ran under.
    pub env: EnvConfig,
    /// How the metrics were computed.
    pub metrics: MetricsConfig,
    /// The part of the split this run evaluates (`--shard K/N`); absent for the whole split,
    /// so an unsharded run's file reads as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
}

/// One journal line: the episode's results and its predictions.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Finished {
    pub episode: EpisodeLine,
    pub predictions: Vec<PredictionStep>,
}

/// Checks or writes `eval_config.json`, then returns the journal's finished episodes by id.
pub(crate) fn open(
    out_dir: &Path,
    fp: &Fingerprint,
) -> Result<(BTreeMap<u64, Finished>, Journal), EvalError> {
    std::fs::create_dir_all(out_dir).map_err(EvalError::io(out_dir))?;
    let partial = out_dir.join(PARTIAL_FILE);
    let done = if partial.exists() {
        check_fingerprint(out_dir, fp)?;
        read_partial(&partial)?
    } else {
        BTreeMap::new()
    };
    let json = serde_json::to_vec_pretty(fp).expect("in-memory JSON serialisation");
    write_atomic(&out_dir.join(CONFIG_FILE), &json)?;
    // Rewrite the journal with whole lines only, so the next append starts on a fresh line.
    let mut kept = Vec::new();
    for f in done.values() {
        kept.extend(line_bytes(f));
    }
    write_atomic(&partial, &kept)?;
    let file = OpenOptions::new()
        .append(true)
        .open(&partial)
        .map_err(EvalError::io(&partial))?;
    Ok((
        done,
        Journal {
            path: partial,
            file: Mutex::new(file),
        },
    ))
}

fn check_fingerprint(out_dir: &Path, fp: &Fingerprint) -> Result<(), EvalError> {
    let path = out_dir.join(CONFIG_FILE);
    let changed = |stored: String, requested: String| EvalError::OptionsChanged {
        dir: out_dir.to_owned(),
        stored,
        requested,
    };
    let Ok(text) = std::fs::read(&path) else {
        return Err(changed(format!("no readable {CONFIG_FILE}"), describe(fp)));
    };
    match serde_json::from_slice::<Fingerprint>(&text) {
        Ok(stored) if stored == *fp => Ok(()),
        Ok(stored) => {
            let (was, now) = differences(&stored, fp);
            Err(changed(was, now))
        }
        Err(e) => Err(changed(
            format!("unreadable {CONFIG_FILE}: {e}"),
            describe(fp),
        )),
    }
}

fn describe(fp: &Fingerprint) -> String {
    format!(
        "split {}, agent {}, seed {}",
        fp.split_file.display(),
        fp.agent,
        fp.seed
    )
}

/// The options that differ, as the stored run had them and as this run asks.
pub(crate) fn differences(stored: &Fingerprint, fp: &Fingerprint) -> (String, String) {
    let mut was = Vec::new();
    let mut now = Vec::new();
    let mut differ = |same: bool, a: String, b: String| {
        if !same {
            was.push(a);
            now.push(b);
        }
    };
    differ(
        stored.split_file == fp.split_file,
        format!("split {}", stored.split_file.display()),
        format!("split {}", fp.split_file.display()),
    );
    differ(
        stored.gt_file == fp.gt_file,
        format!("ground truth {}", stored.gt_file.display()),
        format!("ground truth {}", fp.gt_file.display()),
    );
    let recorded = |h: &str| {
        if h.is_empty() {
            "none recorded".to_owned()
        } else {
            h.to_owned()
        }
    };
    differ(
        stored.split_fnv1a == fp.split_fnv1a,
        format!("split content {}", recorded(&stored.split_fnv1a)),
        format!("split content {} (the file changed)", fp.split_fnv1a),
    );
    differ(
        stored.gt_fnv1a == fp.gt_fnv1a,
        format!("ground-truth content {}", recorded(&stored.gt_fnv1a)),
        format!("ground-truth content {} (the file changed)", fp.gt_fnv1a),
    );
    differ(
        stored.agent == fp.agent,
        format!("agent {}", stored.agent),
        format!("agent {}", fp.agent),
    );
    differ(
        stored.seed == fp.seed,
        format!("seed {}", stored.seed),
        format!("seed {}", fp.seed),
    );
    differ(
        stored.env == fp.env,
        format!("env config {:?}", stored.env),
        "another env config".to_owned(),
    );
    differ(
        stored.metrics == fp.metrics,
        format!("metrics config {:?}", stored.metrics),
        format!("metrics config {:?}", fp.metrics),
    );
    let part = |s: Option<Shard>| s.map_or("the whole split".to_owned(), |s| format!("part {s}"));
    differ(stored.shard == fp.shard, part(stored.shard), part(fp.shard));
    (was.join(", "), now.join(", "))
}

/// Writes `out_dir`'s `eval_config.json` (`fp`) and its journal holding `done` in episode
/// order: the directory then resumes as a run of `fp` that finished all of `done`.
pub(crate) fn write_whole(
    out_dir: &Path,
    fp: &Fingerprint,
    done: &BTreeMap<u64, Finished>,
) -> Result<(), EvalError> {
    std::fs::create_dir_all(out_dir).map_err(EvalError::io(out_dir))?;
    let json = serde_json::to_vec_pretty(fp).expect("in-memory JSON serialisation");
    write_atomic(&out_dir.join(CONFIG_FILE), &json)?;
    let mut kept = Vec::new();
    for f in done.values() {
        kept.extend(line_bytes(f));
    }
    write_atomic(&out_dir.join(PARTIAL_FILE), &kept)
}

/// FNV-1a (64-bit) of a file's bytes as 16 hex digits: which file content a run read. (The
/// same function as `sasra_model::file_digest`; the evaluator depends on no model crate.)
pub(crate) fn file_digest(path: &Path) -> Result<String, EvalError> {
    let bytes = std::fs::read(path).map_err(EvalError::io(path))?;
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    Ok(format!("{h:016x}"))
}

/// The whole lines of the journal; a last line without its newline was cut by a kill and is
/// dropped. A repeated episode keeps its first line.
fn read_partial(path: &Path) -> Result<BTreeMap<u64, Finished>, EvalError> {
    let bytes = std::fs::read(path).map_err(EvalError::io(path))?;
    let Some(end) = bytes.iter().rposition(|&b| b == b'\n') else {
        return Ok(BTreeMap::new());
    };
    let mut done = BTreeMap::new();
    for (i, line) in bytes[..end].split(|&b| b == b'\n').enumerate() {
        if line.is_empty() {
            continue;
        }
        let f: Finished = serde_json::from_slice(line).map_err(|e| EvalError::PartialLine {
            path: path.to_owned(),
            line: i + 1,
            problem: e.to_string(),
        })?;
        done.entry(f.episode.episode_id).or_insert(f);
    }
    Ok(done)
}

fn line_bytes(f: &Finished) -> Vec<u8> {
    let mut line = serde_json::to_vec(f).expect("in-memory JSON serialisation");
    line.push(b'\n');
    line
}

/// The open journal; threads append whole lines through it.
#[derive(Debug)]
pub(crate) struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

impl Journal {
    /// Appends one line in a single write and flushes it.
    pub fn append(&self, f: &Finished) -> Result<(), EvalError> {
        let line = line_bytes(f);
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(&line)
            .and_then(|()| file.flush())
            .map_err(EvalError::io(&self.path))
    }
}
