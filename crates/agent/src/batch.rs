//! A trained model stepping many episodes at once (VLN-CE's vectorised environments): per
//! wave one [`Model::begin`] over the instructions, then per step one
//! [`Backbones::encode_frames`] over every running episode's frames and one [`Model::step`],
//! greedy as [`crate::LearnedPolicy`] is. Episodes that end are dropped from the model's state
//! ([`RolloutState::retain`]), so a wave shrinks as its episodes STOP.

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
            state: None,
            rows: Vec::new(),
            prev_actions: vec![0; batch],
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

/// A model stepping a wave of episodes greedily, one slot per episode.
#[derive(Debug)]
pub struct LearnedBatchPolicy {
    model: Arc<Model>,
    backbones: Arc<Backbones>,
    /// One running map per slot.
    observers: Vec<Observer>,
    state: Option<RolloutState>,
    /// The slot of each agent (row) of `state`, ascending.
    rows: Vec<usize>,
    /// Per slot: 0 at the start, `1 + a` after action `a`.
    prev_actions: Vec<u8>,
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
        self.state = None;
        let instructions: Vec<&[u32]> = episodes
            .iter()
            .map(|e| e.instruction_tokens.as_slice())
            .collect();
        self.state = Some(self.model.begin(&instructions).map_err(|e| {
            let culprit = episodes
                .iter()
                .find(|ep| self.model.begin(&[&ep.instruction_tokens]).is_err());
            match culprit {
                Some(ep) => AgentError::Options {
                    field: "instruction",
                    problem: format!("episode {}: {e}", ep.episode_id),
                },
                None => AgentError::Model(e),
            }
        })?);
        self.rows = (0..episodes.len()).collect();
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
        self.drop_finished(slots)?;
        self.observe(slots, observations)?;
        let frames: Vec<StepObs> = slots
            .iter()
            .zip(observations)
            .map(|(&s, obs)| self.observers[s].step_obs(obs))
            .collect();
        let feats = self.backbones.encode_frames(&frames)?;
        let maps: Vec<f32> = slots
            .iter()
            .flat_map(|&s| self.observers[s].map_tokens().iter().copied())
            .collect();
        let prev: Vec<u8> = slots.iter().map(|&s| self.prev_actions[s]).collect();
        let state = self.state.as_mut().ok_or_else(not_started)?;
        Ok(self.model.step(state, &feats, &maps, &prev)?)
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

    /// Drops from the model's state the agents whose slots are not in `slots`.
    fn drop_finished(&mut self, slots: &[usize]) -> Result<(), AgentError> {
        let state = self.state.as_mut().ok_or_else(not_started)?;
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
        state.retain(&rows)?;
        self.rows = slots.to_vec();
        Ok(())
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
