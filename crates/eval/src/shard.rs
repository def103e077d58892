//! One evaluation spread over machines: the K-th of N deterministic parts of a split, each run
//! and resumed on its own (`--shard K/N`), and the parts merged into the files an unsharded run
//! writes, byte for byte.
//!
//! A part holds whole units of the split in file order, unit u going to part u mod N: a unit is
//! one episode for [`crate::evaluate`], one wave of `batch` consecutive episodes for
//! [`crate::evaluate_batched`] (a learned agent's results may depend on which episodes share
//! its wave, so waves are never cut). The assignment depends on the split, N and the batch
//! alone, so a part re-run anywhere holds the same episodes.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::evaluate::{finish_into, read_split_ids};
use crate::output::{read_episodes, PredictionStep, EPISODES_FILE, PREDICTIONS_FILE};
use crate::resume::{self, Fingerprint, Finished, CONFIG_FILE};
use crate::EvalError;
use sasra_metrics::Aggregate;

/// Part `index` of `count` (0-based, as Slurm's array indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Whether unit `unit` (an episode, or a wave of a batched run, by position in the split)
    /// belongs to this part.
    pub fn holds(&self, unit: usize) -> bool {
        unit % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/N` with `0 <= K < N`.
    ///
    /// ```
    /// use sasra_eval::Shard;
    /// assert_eq!("2/8".parse::<Shard>(), Ok(Shard { index: 2, count: 8 }));
    /// assert!("8/8".parse::<Shard>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Shard, String> {
        let expected = || format!("{s:?}: expected K/N with 0 <= K < N, such as 0/4");
        let (k, n) = s.split_once('/').ok_or_else(expected)?;
        let (index, count) = (
            k.trim().parse().map_err(|_| expected())?,
            n.trim().parse().map_err(|_| expected())?,
        );
        if index >= count {
            return Err(expected());
        }
        Ok(Shard { index, count })
    }
}

/// Merges the finished parts in `parts` (directories of `--shard K/N` runs of one evaluation)
/// into `out`: `stats.json`, `episodes.jsonl` and `predictions.json` equal to an unsharded
/// run's, its `eval_config.json` and a journal in episode order, so `out` is what the
/// unsharded run would have left.
///
/// # Errors
/// [`EvalError::Merge`] naming the part that is foreign (another agent, split, seed, options or
/// part count), duplicated, missing or unfinished, or an episode held twice or by no part.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Aggregate, EvalError> {
    let refuse = |part: &Path, problem: String| EvalError::Merge {
        part: part.to_path_buf(),
        problem,
    };
    let first = parts.first().ok_or_else(|| EvalError::Merge {
        part: out.to_path_buf(),
        problem: "no parts given; expected the directories of the --shard K/N runs".into(),
    })?;
    let mut by_index: BTreeMap<usize, (&PathBuf, Fingerprint)> = BTreeMap::new();
    let mut common: Option<Fingerprint> = None;
    for part in parts {
        let fp = read_fingerprint(part)?;
        let shard = fp
            .shard
            .ok_or_else(|| refuse(part, "was not run with --shard K/N".into()))?;
        let whole = Fingerprint {
            shard: None,
            ..fp.clone()
        };
        match &common {
            None => common = Some(whole),
            Some(c) if *c == whole => {}
            Some(c) => {
                let (was, now) = resume::differences(c, &whole);
                return Err(refuse(
                    part,
                    format!(
                        "belongs to another evaluation: {now}, where {} has {was}",
                        first.display()
                    ),
                ));
            }
        }
        if let Some((other, o)) = by_index.get(&shard.index) {
            let same = o.shard.map(|s| s.count) == Some(shard.count);
            return Err(refuse(
                part,
                if same {
                    format!("is part {shard} again: {} is that part", other.display())
                } else {
                    format!("is part {shard}, {} is part {:?}", other.display(), o.shard)
                },
            ));
        }
        by_index.insert(shard.index, (part, fp));
    }
    let whole = common.expect("at least one part was read");
    let counts: Vec<usize> = by_index
        .values()
        .filter_map(|(_, fp)| fp.shard.map(|s| s.count))
        .collect();
    let count = counts[0];
    if let Some((part, fp)) = by_index
        .values()
        .find(|(_, fp)| fp.shard.map(|s| s.count) != Some(count))
    {
        let s = fp.shard.expect("checked above");
        return Err(refuse(
            part,
            format!(
                "is part {s}, but {} is one of {count} parts",
                first.display()
            ),
        ));
    }
    if let Some(missing) = (0..count).find(|k| !by_index.contains_key(k)) {
        return Err(EvalError::Merge {
            part: out.to_path_buf(),
            problem: format!("part {missing}/{count} is missing: give its directory too"),
        });
    }
    let ids = read_split_ids(&whole)?;
    let mut done: BTreeMap<u64, Finished> = BTreeMap::new();
    let mut holder: BTreeMap<u64, &PathBuf> = BTreeMap::new();
    for (part, _) in by_index.values() {
        for f in read_finals(part)? {
            let id = f.episode.episode_id;
            if !ids.contains(&id) {
                return Err(refuse(
                    part,
                    format!("holds episode {id}, which is not in the split"),
                ));
            }
            if let Some(other) = holder.insert(id, part) {
                return Err(refuse(
                    part,
                    format!("holds episode {id}, which {} holds too", other.display()),
                ));
            }
            done.insert(id, f);
        }
    }
    if let Some(id) = ids.iter().find(|id| !done.contains_key(id)) {
        return Err(EvalError::Merge {
            part: out.to_path_buf(),
            problem: format!("no part holds episode {id} of the split"),
        });
    }
    resume::write_whole(out, &whole, &done)?;
    finish_into(&whole.split_file, out, done)
}

fn read_fingerprint(part: &Path) -> Result<Fingerprint, EvalError> {
    let path = part.join(CONFIG_FILE);
    let text = std::fs::read(&path).map_err(|e| EvalError::Merge {
        part: part.to_path_buf(),
        problem: format!("{CONFIG_FILE}: {e}; expected the directory of a --shard K/N run"),
    })?;
    serde_json::from_slice(&text).map_err(|e| EvalError::Merge {
        part: part.to_path_buf(),
        problem: format!("{CONFIG_FILE}: {e}"),
    })
}

/// A finished part's episodes with their predictions, from its final files.
fn read_finals(part: &Path) -> Result<Vec<Finished>, EvalError> {
    let unfinished = |what: String| EvalError::Merge {
        part: part.to_path_buf(),
        problem: format!("{what}: the part has not finished; run it again to resume it"),
    };
    let episodes_file = part.join(EPISODES_FILE);
    let predictions_file = part.join(PREDICTIONS_FILE);
    if !episodes_file.is_file() || !predictions_file.is_file() {
        return Err(unfinished(format!(
            "no {EPISODES_FILE} or {PREDICTIONS_FILE}"
        )));
    }
    let lines = read_episodes(&episodes_file)?;
    let text = std::fs::read(&predictions_file).map_err(EvalError::io(&predictions_file))?;
    let mut predictions: BTreeMap<String, Vec<PredictionStep>> = serde_json::from_slice(&text)
        .map_err(|e| EvalError::Merge {
            part: part.to_path_buf(),
            problem: format!("{PREDICTIONS_FILE}: {e}"),
        })?;
    lines
        .into_iter()
        .map(|episode| {
            let key = episode.episode_id.to_string();
            let predictions = predictions
                .remove(&key)
                .ok_or_else(|| unfinished(format!("episode {key} has no predictions")))?;
            Ok(Finished {
                episode,
                predictions,
            })
        })
        .collect()
}
