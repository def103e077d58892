//! Agents that act for many episodes at once: a learned agent calls its model once per step
//! for a whole batch (VLN-CE runs many environments side by side). The evaluator steps the
//! episodes of a batch through [`BatchPolicy`] and never sees how the actions are computed.

use sasra_env::{Action, EpisodeSpec, Observations, Policy, SensorSet};
use std::sync::Arc;

use crate::AgentFactory;

/// An agent for a batch of episodes run side by side, each in a slot `0..batch`.
///
/// The evaluator calls [`BatchPolicy::start`] with a wave of episodes, then
/// [`BatchPolicy::act`] once per step with the slots whose episodes are still running, until
/// none is; then the next wave. A slot left out of `act` has finished and is not asked again
/// before the next `start`, so a policy may forget it (a learned one drops its rows).
pub trait BatchPolicy {
    /// The sensors this agent reads; the environments render only these.
    fn sensors(&self) -> SensorSet;

    /// Starts `episodes[i]` in slot `i`, forgetting every earlier episode.
    ///
    /// # Errors
    /// A message naming the episode the agent cannot run (an instruction its model cannot
    /// read, say).
    fn start(&mut self, episodes: &[&EpisodeSpec]) -> Result<(), String>;

    /// The next action of each slot in `slots` (ascending, a subset of the previous call's),
    /// whose observations are `observations`, in the same order.
    ///
    /// # Errors
    /// A message when the observations do not fit the agent.
    fn act(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<Action>, String>;
}

/// Makes the batch agent of an evaluation, as [`AgentFactory`] makes per-episode ones.
pub trait BatchAgentFactory: std::fmt::Debug + Send + Sync {
    /// The agent's name, for tables and messages (`sasra`, ...).
    fn name(&self) -> String;

    /// What identifies this agent's results (see [`AgentFactory::identity`]); the evaluator
    /// adds the batch size to it.
    fn identity(&self) -> serde_json::Value {
        serde_json::Value::String(self.name())
    }

    /// A fresh agent for waves of up to `batch` episodes; `seed` feeds any randomness it has.
    ///
    /// # Errors
    /// A message when the agent cannot be made.
    fn build(&self, seed: u64, batch: usize) -> Result<Box<dyn BatchPolicy + Send>, String>;
}

/// Any per-episode agent as a batch agent: one policy per slot, each acting alone. Its actions
/// are the per-episode agent's, so [`crate::evaluate_batched`] gives the same episodes as
/// [`crate::evaluate`] for it.
#[derive(Debug, Clone)]
pub struct PolicyBatch(pub Arc<dyn AgentFactory>);

impl BatchAgentFactory for PolicyBatch {
    fn name(&self) -> String {
        self.0.name()
    }

    fn identity(&self) -> serde_json::Value {
        self.0.identity()
    }

    fn build(&self, seed: u64, _batch: usize) -> Result<Box<dyn BatchPolicy + Send>, String> {
        let sensors = self.0.build(seed)?.sensors();
        Ok(Box::new(Policies {
            factory: Arc::clone(&self.0),
            seed,
            sensors,
            slots: Vec::new(),
        }))
    }
}

/// The policies of [`PolicyBatch`], one per slot of the current wave.
struct Policies {
    factory: Arc<dyn AgentFactory>,
    seed: u64,
    sensors: SensorSet,
    slots: Vec<Box<dyn Policy + Send>>,
}

impl BatchPolicy for Policies {
    fn sensors(&self) -> SensorSet {
        self.sensors
    }

    fn start(&mut self, episodes: &[&EpisodeSpec]) -> Result<(), String> {
        self.slots.clear();
        for episode in episodes {
            let mut policy = self.factory.build(self.seed)?;
            policy.reset(episode);
            self.slots.push(policy);
        }
        Ok(())
    }

    fn act(
        &mut self,
        slots: &[usize],
        observations: &[&Observations],
    ) -> Result<Vec<Action>, String> {
        slots
            .iter()
            .zip(observations)
            .map(|(&slot, obs)| match self.slots.get_mut(slot) {
                Some(policy) => Ok(policy.act(obs)),
                None => Err(format!("slot {slot} was not started")),
            })
            .collect()
    }
}
