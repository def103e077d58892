//! One batch agent over one split: the episodes in waves of `batch` (consecutive in the split's
//! order), each wave's environments stepped in parallel and its agent asked once per step for
//! every episode still running. The results go through the same journal and final files as
//! [`crate::evaluate`]'s.

use rayon::prelude::*;
use sasra_data::GroundTruthMap;
use sasra_env::{Action, Env, EpisodeRecord, EpisodeSpec, Observations, SensorSet, World};
use sasra_metrics::Aggregate;
use std::collections::btree_map::Entry;
use std::collections::BTreeMap;
use std::sync::Arc;

use crate::evaluate::{finish, load_split, open_journal, score};
use crate::resume::Finished;
use crate::{load_worlds, BatchAgentFactory, BatchPolicy, EvalError, EvalOptions};

/// Runs `agent` on every episode of the split, `batch` episodes side by side, and writes the
/// results into `opts.out_dir` as [`crate::evaluate`] does (`opts.agent` is not used);
/// `progress(done, total)` is called as episodes finish.
///
/// The waves are the split's episodes in file order, `batch` at a time; a wave runs until its
/// last episode ends, its agent dropping the ones that have. Which episodes share a wave thus
/// depends on the split and `batch` alone, never on threads, so the results do not depend on
/// the thread count. A learned agent's results may depend on `batch` (its batched arithmetic
/// rounds differently), so the batch size is part of the run's identity in
/// `eval_config.json`: `{"agent": ..., "batch": N}`. A resumed run reruns every wave that
/// holds an unfinished episode, whole, so it ends with the same bytes as one that ran through.
///
/// # Errors
/// An [`EvalError`] naming the file, scene or episode that stopped it; a `batch` of 0 is
/// [`EvalError::BatchSize`]. Episodes finished before the error stay in the journal.
pub fn evaluate_batched(
    opts: &EvalOptions,
    agent: Arc<dyn BatchAgentFactory>,
    batch_size: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Aggregate, EvalError> {
    if batch_size == 0 {
        return Err(EvalError::BatchSize { batch: batch_size });
    }
    let (specs, gt, gt_file) = load_split(opts)?;
    // A part of a sharded run holds whole waves (see crate::Shard).
    let mine: Vec<&[EpisodeSpec]> = specs
        .chunks(batch_size)
        .enumerate()
        .filter(|(w, _)| opts.shard.is_none_or(|s| s.holds(*w)))
        .map(|(_, wave)| wave)
        .collect();
    let specs: Vec<EpisodeSpec> = mine.iter().flat_map(|w| w.iter().cloned()).collect();
    let identity = batch_identity(agent.identity(), batch_size);
    let (mut done, journal) = open_journal(opts, &specs, gt_file, identity)?;
    let waves: Vec<&[EpisodeSpec]> = mine
        .into_iter()
        .filter(|wave| wave.iter().any(|s| !done.contains_key(&s.episode_id)))
        .collect();
    let needed: Vec<&EpisodeSpec> = waves.iter().flat_map(|wave| wave.iter()).collect();
    let worlds = load_worlds(&needed, &opts.scenes_dir, &opts.env)?;
    let total = specs.len();
    progress(done.len(), total);
    let name = agent.name();
    let mut policy = agent
        .build(opts.seed, batch_size)
        .map_err(|problem| agent_error(&name, problem))?;
    let ctx = WaveContext {
        worlds: &worlds,
        gt: &gt,
        opts,
        sensors: if opts.render_all {
            SensorSet::ALL
        } else {
            policy.sensors()
        },
        name: &name,
    };
    for wave in waves {
        run_wave(wave, &ctx, policy.as_mut(), &mut |f| {
            // A rerun wave's episodes that the journal already holds keep their first line.
            if let Entry::Vacant(entry) = done.entry(f.episode.episode_id) {
                journal.append(&f)?;
                entry.insert(f);
                progress(done.len(), total);
            }
            Ok(())
        })?;
    }
    finish(opts, done)
}

/// The agent's identity with the batch size: `{..., "batch": N}` for an object, else
/// `{"agent": identity, "batch": N}`.
fn batch_identity(identity: serde_json::Value, batch: usize) -> serde_json::Value {
    match identity {
        serde_json::Value::Object(mut map) => {
            map.insert("batch".to_owned(), batch.into());
            serde_json::Value::Object(map)
        }
        other => serde_json::json!({ "agent": other, "batch": batch }),
    }
}

fn agent_error(name: &str, problem: String) -> EvalError {
    EvalError::Agent {
        name: name.to_owned(),
        problem,
    }
}

/// What every wave of one evaluation shares.
struct WaveContext<'a> {
    worlds: &'a BTreeMap<String, Arc<World>>,
    gt: &'a GroundTruthMap,
    opts: &'a EvalOptions,
    sensors: SensorSet,
    name: &'a str,
}

/// One episode of a wave: its environment, its record so far and its last observations.
struct Slot<'a> {
    spec: &'a EpisodeSpec,
    env: Env,
    record: EpisodeRecord,
    obs: Observations,
    running: bool,
}

impl<'a> Slot<'a> {
    fn reset(spec: &'a EpisodeSpec, ctx: &WaveContext) -> Result<Slot<'a>, EvalError> {
        let episode_id = spec.episode_id;
        let world = ctx
            .worlds
            .get(&spec.scene_id)
            .ok_or_else(|| EvalError::Scene {
                scene_id: spec.scene_id.clone(),
                episode_id,
                problem: "not loaded".to_owned(),
            })?;
        let mut env = Env::new(Arc::clone(world), ctx.opts.env.clone());
        env.set_sensors(ctx.sensors);
        let obs = env
            .reset(spec)
            .map_err(|source| EvalError::Env { episode_id, source })?;
        Ok(Slot {
            spec,
            record: EpisodeRecord::begin(&env, &obs),
            env,
            obs,
            running: true,
        })
    }

    /// Takes `action`; the finished episode's results when it ended.
    fn step(&mut self, action: Action, ctx: &WaveContext) -> Result<Option<Finished>, EvalError> {
        let episode_id = self.spec.episode_id;
        let (done, _) = self
            .record
            .step(&mut self.env, &mut self.obs, action)
            .map_err(|source| EvalError::Env { episode_id, source })?;
        if !done {
            return Ok(None);
        }
        self.running = false;
        let gt = ctx
            .gt
            .get(&episode_id)
            .ok_or_else(|| EvalError::GroundTruthEntryMissing {
                episode_id,
                path: ctx.opts.split_file.clone(),
            })?;
        score(&self.record, gt, ctx.opts).map(Some)
    }
}

/// Runs one wave to its end; `finished` receives each episode as it ends (in slot order
/// within a step).
fn run_wave(
    wave: &[EpisodeSpec],
    ctx: &WaveContext,
    policy: &mut dyn BatchPolicy,
    finished: &mut dyn FnMut(Finished) -> Result<(), EvalError>,
) -> Result<(), EvalError> {
    let specs: Vec<&EpisodeSpec> = wave.iter().collect();
    policy
        .start(&specs)
        .map_err(|problem| agent_error(ctx.name, problem))?;
    let mut slots = specs
        .par_iter()
        .map(|spec| Slot::reset(spec, ctx))
        .collect::<Result<Vec<Slot>, EvalError>>()?;
    loop {
        let live: Vec<usize> = (0..slots.len()).filter(|&i| slots[i].running).collect();
        if live.is_empty() {
            return Ok(());
        }
        let actions = act(policy, &slots, &live, ctx.name)?;
        let running: Vec<&mut Slot> = slots.iter_mut().filter(|s| s.running).collect();
        let results: Vec<Result<Option<Finished>, EvalError>> = running
            .into_par_iter()
            .zip(actions)
            .map(|(slot, action)| slot.step(action, ctx))
            .collect();
        for result in results {
            if let Some(f) = result? {
                finished(f)?;
            }
        }
    }
}

/// The policy's actions for the `live` slots, one each.
fn act(
    policy: &mut dyn BatchPolicy,
    slots: &[Slot],
    live: &[usize],
    name: &str,
) -> Result<Vec<Action>, EvalError> {
    let observations: Vec<&Observations> = live.iter().map(|&i| &slots[i].obs).collect();
    let actions = policy.act(live, &observations).map_err(|problem| {
        let ids: Vec<String> = live
            .iter()
            .map(|&i| slots[i].spec.episode_id.to_string())
            .collect();
        agent_error(name, format!("episodes {}: {problem}", ids.join(", ")))
    })?;
    if actions.len() != live.len() {
        return Err(agent_error(
            name,
            format!(
                "{} actions for {} running episodes",
                actions.len(),
                live.len()
            ),
        ));
    }
    Ok(actions)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_batch_size_joins_the_identity() {
        let named = batch_identity(serde_json::json!("random"), 4);
        assert_eq!(named, serde_json::json!({"agent": "random", "batch": 4}));
        let learned = serde_json::json!({"agent": "sasra", "weights": {"checkpoint": "c"}});
        assert_eq!(
            batch_identity(learned, 16),
            serde_json::json!({"agent": "sasra", "weights": {"checkpoint": "c"}, "batch": 16})
        );
    }
}
