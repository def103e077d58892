//! `reproduce --take`: the finished parts of the same reproduction made elsewhere, taken into
//! this one so that only the rest is computed here.
//!
//! A collection holds what a reproduction's tables are made of, without its checkpoints:
//! each evaluation's `stats.json` and `episodes.jsonl` (gzipped or not), and each training
//! run's `run.json`, `state.json`, `results.json` and `log.jsonl`. An evaluation is taken when
//! its episodes are exactly the ones this reproduction evaluates. A training run is taken only
//! when nothing left to do here needs its checkpoint: every evaluation of it is finished here
//! or taken, and for teacher forcing its DAgger run is taken too (the DAgger run starts from
//! teacher forcing's best checkpoint). A part that is not taken is computed here as if the
//! collection did not exist; same seed, same bytes.

use super::{
    first_difference, read_json, Experiment, Unit, BENCH_FIELDS, IDENTITY_FIELDS, IDENTITY_FILE,
};
use anyhow::{bail, Context, Result};
use flate2::read::MultiGzDecoder;
use sasra_eval::{EpisodeLine, EPISODES_FILE, STATS_FILE};
use sasra_experiments::plan::{Agent, Phase};
use sasra_protocol::{LOG_FILE, RESULTS_FILE, RUN_FILE, STATE_FILE};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::{Path, PathBuf};

/// How many parts a collection gave.
#[derive(Debug, Default)]
pub(super) struct Taken {
    pub evaluations: usize,
    pub runs: usize,
}

impl Experiment {
    /// Takes from `from` every part of `units` that is finished there and not here.
    pub(super) fn take(&self, units: &[Unit], from: &Path) -> Result<Taken> {
        self.check_collection(from)?;
        let mut taken = Taken::default();
        // Each evaluation split's episode ids, read once.
        let mut split_ids: BTreeMap<&str, BTreeSet<u64>> = BTreeMap::new();
        for unit in units {
            if let Unit::Eval { agent, seed, split } = *unit {
                let here = self.eval_dir(agent, seed, split);
                if evaluated(&here) {
                    continue;
                }
                if !split_ids.contains_key(split) {
                    split_ids.insert(split, self.split_ids(split)?);
                }
                let there = relocate(&here, &self.out, from)?;
                if self.take_eval(split, &split_ids[split], &there, &here)? {
                    taken.evaluations += 1;
                }
            }
        }
        // Backwards, so that a DAgger run is decided before the teacher forcing it starts from.
        for unit in units.iter().rev() {
            let Unit::Train { arm, phase, seed } = *unit else {
                continue;
            };
            let here = self.run_dir(arm, phase, seed);
            if finished(&here) {
                continue;
            }
            let agent = Agent::Learned {
                arm: arm.key,
                phase,
            };
            let evaluations_done = units.iter().all(|u| match *u {
                Unit::Eval {
                    agent: a,
                    seed: s,
                    split,
                } if a == agent && s == seed => evaluated(&self.eval_dir(a, s, split)),
                _ => true,
            });
            let dagger_done = phase == Phase::Dagger
                || !arm.dagger
                || finished(&self.run_dir(arm, Phase::Dagger, seed));
            if !evaluations_done || !dagger_done {
                continue;
            }
            let there = relocate(&here, &self.out, from)?;
            if take_run(&there, &here)? {
                taken.runs += 1;
            }
        }
        Ok(taken)
    }

    /// Refuses a collection of another scale, encoders or benchmark, naming the field.
    fn check_collection(&self, from: &Path) -> Result<()> {
        let identity = from.join(IDENTITY_FILE);
        let have = read_json(&identity).with_context(|| {
            format!(
                "--take {}: not a reproduction's collection (it has no readable {IDENTITY_FILE})",
                from.display()
            )
        })?;
        let want = self.identity();
        if let Some(field) = first_difference(&have, &want, IDENTITY_FIELDS) {
            bail!(
                "--take: {} is {} (field `{field}`), but this reproduction's is {}",
                identity.display(),
                have[field],
                want[field]
            );
        }
        let theirs = from.join("bench").join("benchmark.json");
        if theirs.is_file() {
            let have = read_json(&theirs)?;
            let want = self.bench_identity()?;
            if let Some(field) = first_difference(&have, &want, BENCH_FIELDS) {
                bail!(
                    "--take: {}: field `{field}` is {}, but this reproduction's benchmark has {}",
                    theirs.display(),
                    have[field],
                    want[field]
                );
            }
        }
        Ok(())
    }

    /// The episode ids of an evaluation split of this reproduction.
    fn split_ids(&self, split: &str) -> Result<BTreeSet<u64>> {
        let file = self.split_file(split);
        Ok(sasra_data::read_dataset(&file)?
            .episodes
            .iter()
            .map(|e| e.episode_id)
            .collect())
    }

    /// Copies one finished evaluation, after checking that its episodes are this
    /// reproduction's; `false` when the collection does not have it.
    fn take_eval(
        &self,
        split: &str,
        want: &BTreeSet<u64>,
        there: &Path,
        here: &Path,
    ) -> Result<bool> {
        let stats = there.join(STATS_FILE);
        let Some(episodes) = read_maybe_gzipped(&there.join(EPISODES_FILE))? else {
            return Ok(false);
        };
        if !stats.is_file() {
            return Ok(false);
        }
        let file = there.join(EPISODES_FILE);
        let mut ids = BTreeSet::new();
        for (i, line) in episodes.lines().enumerate() {
            let e: EpisodeLine = serde_json::from_str(line).with_context(|| {
                format!(
                    "--take: {} (or .gz), line {}: not an evaluated episode",
                    file.display(),
                    i + 1
                )
            })?;
            ids.insert(e.episode_id);
        }
        if ids != *want {
            bail!(
                "--take: {} holds {} episodes, not the {} of {} that this reproduction evaluates",
                file.display(),
                ids.len(),
                want.len(),
                self.split_file(split).display()
            );
        }
        let stats_text = std::fs::read(&stats)
            .with_context(|| format!("--take: cannot read {}", stats.display()))?;
        write_bytes(&here.join(EPISODES_FILE), episodes.as_bytes())?;
        // The statistics last: their presence says the evaluation is whole.
        write_bytes(&here.join(STATS_FILE), &stats_text)?;
        Ok(true)
    }
}

/// Copies a finished training run's records (not its checkpoints); `false` when the
/// collection does not have it finished.
fn take_run(there: &Path, here: &Path) -> Result<bool> {
    if !finished(there) {
        return Ok(false);
    }
    let Some(log) = read_maybe_gzipped(&there.join(LOG_FILE))? else {
        return Ok(false);
    };
    let read = |f: &str| -> Result<Vec<u8>> {
        let p = there.join(f);
        std::fs::read(&p).with_context(|| format!("--take: cannot read {}", p.display()))
    };
    let (run, state, results) = (read(RUN_FILE)?, read(STATE_FILE)?, read(RESULTS_FILE)?);
    write_bytes(&here.join(LOG_FILE), log.as_bytes())?;
    write_bytes(&here.join(RUN_FILE), &run)?;
    write_bytes(&here.join(STATE_FILE), &state)?;
    // The results last: their presence says the run is finished.
    write_bytes(&here.join(RESULTS_FILE), &results)?;
    Ok(true)
}

/// Whether an evaluation's outputs are whole in `dir`.
pub(super) fn evaluated(dir: &Path) -> bool {
    dir.join(STATS_FILE).is_file() && dir.join(EPISODES_FILE).is_file()
}

/// Whether the evaluation in `dir` was taken from a collection rather than run here: whole,
/// without the configuration an evaluation run here records.
pub(super) fn taken_evaluation(dir: &Path) -> bool {
    evaluated(dir) && !dir.join(sasra_eval::CONFIG_FILE).is_file()
}

/// Whether the training run in `dir` has finished (its `results.json` says so).
pub(super) fn finished(dir: &Path) -> bool {
    read_json(&dir.join(STATE_FILE)).is_ok_and(|v| v["finished"] == true)
        && dir.join(RESULTS_FILE).is_file()
}

/// `path` (under `root`) at the same place under `other`.
fn relocate(path: &Path, root: &Path, other: &Path) -> Result<PathBuf> {
    let rel = path
        .strip_prefix(root)
        .with_context(|| format!("{} is not under {}", path.display(), root.display()))?;
    Ok(other.join(rel))
}

/// The text of `path`, or of `path.gz` decompressed; `None` when neither exists.
fn read_maybe_gzipped(path: &Path) -> Result<Option<String>> {
    if path.is_file() {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("--take: cannot read {}", path.display()))?;
        return Ok(Some(text));
    }
    let mut gz = path.as_os_str().to_owned();
    gz.push(".gz");
    let gz = PathBuf::from(gz);
    if !gz.is_file() {
        return Ok(None);
    }
    let bytes =
        std::fs::read(&gz).with_context(|| format!("--take: cannot read {}", gz.display()))?;
    let mut text = String::new();
    MultiGzDecoder::new(bytes.as_slice())
        .read_to_string(&mut text)
        .with_context(|| format!("--take: {}: not gzipped UTF-8 text", gz.display()))?;
    Ok(Some(text))
}

fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    sasra_scene::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}
