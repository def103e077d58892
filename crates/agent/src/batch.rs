//! A trained model stepping many episodes at once (VLN-CE's vectorised environments), greedy
//! as [`crate::LearnedPolicy`] is. A wave's slots are cut into groups of [`GROUP_SIZE`]
//! consecutive slots; per wave each group has one [`Model::begin`] over its instructions, then
//! per step one [`Backbones::encode_frames`] and one [`Model::step`] over its running
//! episodes, the groups side by side on the cores (one group's arithmetic leaves cores idle).
//! The grouping follows from the batch size alone, never from the thread count. Episodes that
//! end are dropped from their group's state ([`RolloutState::retain`]), so a wave shrinks as
//! its episodes STOP.

use rayon::prelude::*;
use sasra_env::{Action, EpisodeSpec, Observations, SensorSet};
use sasra_eval::{AgentFactory, BatchAgentFactory, BatchPolicy};
use sasra_model::{Backbones, Model, RolloutState, StepObs};
use std::sync::Arc;

use crate::policy::argmax;
use crate::{AgentError, LearnedAgent, Observer};

impl LearnedAgent {
    /// A fresh batch policy for waves of up to `batch` episodes.
    ///
    /// # Errors
    /// A `batch` of 0, or a map config that does not fit the model.
    pub fn batch_policy(&self, batch: usize) -> Result<LearnedBatchPolicy, AgentError> {
        if batch == 0 {
            return Err(AgentError::Options {
                field: "batch",
                problem: "a batch holds at least one episode".into(),
            });
        }
        let observers = (0..batch)
            .map(|_| Observer::new(&self.cfg, &self.map, &self.env))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(LearnedBatchPolicy {
            model: Arc::clone(&self.model),
            backbones: Arc::clone(&self.backbones),
            observers,
            groups: Vec::new(),
            prev_actions: vec![0; batch],
            step_encoding_held: self.step_encoding_held,
        })
    }
}

impl BatchAgentFactory for LearnedAgent {
    fn name(&self) -> String {
        AgentFactory::name(self)
    }

    fn identity(&self) -> serde_json::Value {
        AgentFactory::identity(self)
    }

    fn build(&self, _seed: u64, batch: usize) -> Result<Box<dyn BatchPolicy + Send>, String> {
        self.batch_policy(batch)
            .map(|p| Box::new(p) as Box<dyn BatchPolicy + Send>)
            .map_err(|e| e.to_string())
    }
}

/// Slots per model call: a wave's slots `[k * GROUP_SIZE, (k + 1) * GROUP_SIZE)` form group
/// `k`. Eight is the model's `branch_chunk` at every preset, the most that one call runs at once.
pub const GROUP_SIZE: usize = 8;

/// A model stepping a wave of episodes greedily, one slot per episode.
#[derive(Debug)]
pub struct LearnedBatchPolicy {
    model: Arc<Model>,
    backbones: Arc<Backbones>,
    /// One running map per slot.
    observers: Vec<Observer>,
    /// The wave's groups of slots, in slot order.
    groups: Vec<Group>,
    /// Per slot: 0 at the start, `1 + a` after action `a`.
    prev_actions: Vec<u8>,
    /// SASRA's decoder reads step 0's encoding throughout (the timer control).
    step_encoding_held: bool,
}

/// One group of a wave: its model state and the slot of each of its agents (rows).
#[derive(Debug)]
struct Group {
    state: RolloutState,
    /// The slot of each agent (row) of `state`, ascending.
    rows: Vec<usize>,
}

impl Group {
    /// Drops from the state the agents whose slots are not in `slots` (this group's running
    /// slots, ascending).
    fn keep(&mut self, slots: &[usize]) -> Result<(), AgentError> {
        if slots == self.rows.as_slice() {
            return Ok(());
        }
        let rows = slots
            .iter()
            .map(|s| {
                self.rows.binary_search(s).map_err(|_| AgentError::Options {
                    field: "slots",
                    problem: format!("slot {s} is not running"),
                })
            })
            .collect::<Result<Vec<usize>, _>>()?;
        if !rows.is_empty() {
            self.state.retain(&rows)?;
        }
        self.rows = slots.to_vec();
        Ok(())
    }
}

impl LearnedBatchPolicy {
    /// Starts `episodes[i]` in slot `i`: one instruction encoding for all of them.
    ///
    /// # Errors
    /// More episodes than slots, or an instruction the model cannot read (the error names its
    /// episode).
    pub fn try_start(&mut self, episodes: &[&EpisodeSpec]) -> Result<(), AgentError> {
        if episodes.len() > self.observers.len() || episodes.is_empty() {
            return Err(AgentError::Options {
                field: "batch",
                problem: format!(
                    "{} episodes for {} slots",
                    episodes.len(),
                    self.observers.len()
                ),
            });
        }
        for (observer, episode) in self.observers.iter_mut().zip(episodes) {
            observer.reset(&episode.start);
        }
        self.prev_actions.fill(0);
        self.groups.clear();
        let groups = episodes
            .chunks(GROUP_SIZE)
            .enumerate()
            .map(|(k, group)| {
                let instructions: Vec<&[u32]> = group
                    .iter()
                    .map(|e| e.instruction_tokens.as_slice())
                    .collect();
                let mut state = self.model.begin(&instructions).map_err(|e| {
                    let culprit = group
                        .iter()
                        .find(|ep| self.model.begin(&[&ep.instruction_tokens]).is_err());
                    match culprit {
                        Some(ep) => AgentError::Options {
                            field: "instruction",
                            problem: format!("episode {}: {e}", ep.episode_id),
                        },
                        None => AgentError::Model(e),
                    }
                })?;
                if self.step_encoding_held {
                    state.hold_step_encoding();
                }
                let first = k * GROUP_SIZE;
                Ok(Group {
                    state,
                    rows: (first..first + group.len()).collect(),
                })
            })
            .collect::<Result<Vec<Group>, AgentError>>()?;
        self.groups = groups;
        Ok(())
    }

    /// The logits of the next action of each slot in `slots` (ascending, still running),
    /// whose observations are `observations`; advances the model's state.
    ///
    /// # Errors
    /// No wave was started, a slot that is not running, or observations that do not fit.
    pub fn logits(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<[f32; 4]>, AgentError> {
        if slots.len() != observations.len() {
            return Err(AgentError::Options {
                field: "observations",
                problem: format!("{} for {} slots", observations.len(), slots.len()),
            });
        }
        if self.groups.is_empty() {
            return Err(not_started());
        }
        if let Some(&s) = slots.iter().find(|&&s| s / GROUP_SIZE >= self.groups.len()) {
            return Err(AgentError::Options {
                field: "slots",
                problem: format!("slot {s} is not running"),
            });
        }
        // Each group's share of `slots` (ascending, so each share is a run of them).
        let mut shares = vec![0..0; self.groups.len()];
        for (k, share) in shares.iter_mut().enumerate() {
            let from = slots.partition_point(|&s| s / GROUP_SIZE < k);
            let to = slots.partition_point(|&s| s / GROUP_SIZE <= k);
            *share = from..to;
        }
        for (group, share) in self.groups.iter_mut().zip(&shares) {
            group.keep(&slots[share.clone()])?;
        }
        self.observe(slots, observations)?;
        let (model, backbones) = (&self.model, &self.backbones);
        let (observers, prev_actions) = (&self.observers, &self.prev_actions);
        let per_group = self
            .groups
            .par_iter_mut()
            .zip(shares)
            .filter(|(_, share)| !share.is_empty())
            .map(|(group, share)| {
                let (slots, observations) = (&slots[share.clone()], &observations[share]);
                let frames: Vec<StepObs> = slots
                    .iter()
                    .zip(observations)
                    .map(|(&s, obs)| observers[s].step_obs(obs))
                    .collect();
                let feats = backbones.encode_frames(&frames)?;
                let maps: Vec<f32> = slots
                    .iter()
                    .flat_map(|&s| observers[s].map_tokens().iter().copied())
                    .collect();
                let prev: Vec<u8> = slots.iter().map(|&s| prev_actions[s]).collect();
                Ok(model.step(&mut group.state, &feats, &maps, &prev)?)
            })
            .collect::<Result<Vec<Vec<[f32; 4]>>, AgentError>>()?;
        Ok(per_group.into_iter().flatten().collect())
    }

    /// The greedy action of each slot in `slots` (the first of equal logits, as
    /// [`crate::LearnedPolicy`] picks).
    ///
    /// # Errors
    /// As [`LearnedBatchPolicy::logits`].
    pub fn try_act(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<Action>, AgentError> {
        let logits = self.logits(slots, observations)?;
        Ok(slots
            .iter()
            .zip(&logits)
            .map(|(&s, l)| {
                let best = argmax(l);
                self.prev_actions[s] = 1 + best as u8;
                Action::from_index(best).unwrap_or(Action::Stop)
            })
            .collect())
    }

    /// Each slot's observations into its map, the slots in parallel.
    fn observe(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<(), AgentError> {
        let mut position = vec![None; self.observers.len()];
        for (k, &s) in slots.iter().enumerate() {
            position[s] = Some(k);
        }
        self.observers
            .par_iter_mut()
            .zip(position)
            .filter_map(|(observer, k)| k.map(|k| (observer, observations[k])))
            .map(|(observer, obs)| observer.observe(obs))
            .collect::<Result<Vec<()>, AgentError>>()?;
        Ok(())
    }
}

fn not_started() -> AgentError {
    AgentError::Options {
        field: "episode",
        problem: "act before start".into(),
    }
}

impl BatchPolicy for LearnedBatchPolicy {
    fn sensors(&self) -> SensorSet {
        SensorSet {
            rgb: true,
            depth: true,
            semantic: self.model.config().uses_map(),
        }
    }

    fn start(&mut self, episodes: &[&EpisodeSpec]) -> Result<(), String> {
        self.try_start(episodes).map_err(|e| e.to_string())
    }

    fn act(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<Action>, String> {
        self.try_act(slots, observations).map_err(|e| e.to_string())
    }
}
