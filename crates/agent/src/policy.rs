//! A trained model as an agent: one action per step, greedy, its recurrent state and decoder
//! history carried between steps so the past is never recomputed.

use sasra_env::{Action, EnvConfig, EpisodeSpec, Observations, Policy, SensorSet};
use sasra_eval::AgentFactory;
use sasra_map::MapConfig;
use sasra_model::{backend, load_checkpoint, Backbones, Model, ModelConfig, RolloutState};
use std::path::Path;
use std::sync::Arc;

use crate::{env_config_for, AgentError, Observer};

/// The frozen backbones' weights, beside `checkpoint.safetensors` in a checkpoint directory.
pub const BACKBONES_FILE: &str = "backbones.safetensors";

/// A model with its frozen backbones, ready to make one [`LearnedPolicy`] per episode.
#[derive(Clone)]
pub struct LearnedAgent {
    pub(crate) model: Arc<Model>,
    pub(crate) backbones: Arc<Backbones>,
    pub(crate) cfg: ModelConfig,
    pub(crate) map: MapConfig,
    pub(crate) env: EnvConfig,
    /// Where the weights came from, for the results' fingerprint.
    source: serde_json::Value,
    /// SASRA's decoder reads step 0's encoding at every step (the timer control).
    pub(crate) step_encoding_held: bool,
}

impl std::fmt::Debug for LearnedAgent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedAgent")
            .field("kind", &self.cfg.kind)
            .field("ablation", &self.cfg.ablation)
            .field("source", &self.source)
            .finish()
    }
}

impl LearnedAgent {
    /// Loads `checkpoint` (`…/checkpoint.safetensors`, with `config.json` and
    /// [`BACKBONES_FILE`] beside it) on the CPU; the agent runs under `env` with its cameras
    /// set to the model's sizes.
    ///
    /// # Errors
    /// A missing or unreadable file, or weights whose shapes do not fit the config.
    pub fn load(checkpoint: &Path, env: &EnvConfig) -> Result<LearnedAgent, AgentError> {
        let (model, cfg) = load_checkpoint(checkpoint)?;
        let backbones_file = checkpoint.with_file_name(BACKBONES_FILE);
        let backbones = Backbones::new(&cfg, &backend::cpu(), 0)?.load(&backbones_file)?;
        let source = serde_json::json!({
            "checkpoint": checkpoint,
            "weights_fnv1a": sasra_model::file_digest(checkpoint)?,
            "backbones_fnv1a": sasra_model::file_digest(&backbones_file)?,
        });
        LearnedAgent::new(model, backbones, &MapConfig::default(), env, source)
    }

    /// An agent from a model in memory (`source` says where it came from).
    ///
    /// # Errors
    /// A map config that does not fit the model.
    pub fn new(
        model: Model,
        backbones: Backbones,
        map: &MapConfig,
        env: &EnvConfig,
        source: serde_json::Value,
    ) -> Result<LearnedAgent, AgentError> {
        let cfg = model.config().clone();
        let map = crate::map_config_for(&cfg, map)?;
        Ok(LearnedAgent {
            env: env_config_for(&cfg, env),
            model: Arc::new(model),
            backbones: Arc::new(backbones),
            cfg,
            map,
            source,
            step_encoding_held: false,
        })
    }

    /// The same agent with SASRA's step encoding held at t = 0 at every step
    /// ([`RolloutState::hold_step_encoding`]): the timer control. Part of the agent's
    /// identity, so its evaluations are its own.
    ///
    /// # Errors
    /// A model without the hybrid action decoder's transformer (it reads no step encoding).
    pub fn with_step_encoding_held(self) -> Result<LearnedAgent, AgentError> {
        let has_clock = self.cfg.kind == sasra_model::ModelKind::Sasra
            && self.cfg.ablation != Some(sasra_model::Ablation::NoHad);
        if !has_clock {
            return Err(AgentError::Options {
                field: "hold_step_encoding",
                problem: format!(
                    "{} reads no step encoding (only SASRA's hybrid action decoder does)",
                    AgentFactory::name(&self)
                ),
            });
        }
        Ok(LearnedAgent {
            step_encoding_held: true,
            ..self
        })
    }

    /// The task contract with this model's cameras: evaluate under this.
    pub fn env_config(&self) -> &EnvConfig {
        &self.env
    }

    /// The model's resolved config.
    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// A fresh policy for one episode.
    ///
    /// # Errors
    /// A map config that does not fit the model.
    pub fn policy(&self) -> Result<LearnedPolicy, AgentError> {
        Ok(LearnedPolicy {
            model: Arc::clone(&self.model),
            backbones: Arc::clone(&self.backbones),
            observer: Observer::new(&self.cfg, &self.map, &self.env)?,
            state: None,
            prev_action: 0,
            episode_id: None,
            step_encoding_held: self.step_encoding_held,
        })
    }
}

impl AgentFactory for LearnedAgent {
    fn name(&self) -> String {
        match self.cfg.ablation {
            Some(a) => format!("{}-{}", self.cfg.kind.name(), a.name()),
            None => self.cfg.kind.name().to_owned(),
        }
    }

    fn identity(&self) -> serde_json::Value {
        let mut id = serde_json::json!({ "agent": self.name(), "weights": self.source });
        if self.step_encoding_held {
            id["step_encoding"] = "held at t = 0".into();
        }
        id
    }

    fn build(&self, _seed: u64) -> Result<Box<dyn Policy + Send>, String> {
        self.policy()
            .map(|p| Box::new(p) as Box<dyn Policy + Send>)
            .map_err(|e| e.to_string())
    }
}

/// One agent stepping a model greedily (the most likely action each step).
#[derive(Debug)]
pub struct LearnedPolicy {
    model: Arc<Model>,
    backbones: Arc<Backbones>,
    observer: Observer,
    state: Option<RolloutState>,
    /// 0 at the start, `1 + a` after action `a`.
    prev_action: u8,
    episode_id: Option<u64>,
    step_encoding_held: bool,
}

impl LearnedPolicy {
    /// The logits of the next action for `obs`, advancing the model's state.
    ///
    /// # Errors
    /// No episode was started, or observations that do not fit the model.
    pub fn logits(&mut self, obs: &Observations) -> Result<[f32; 4], AgentError> {
        let state = self.state.as_mut().ok_or(AgentError::Options {
            field: "episode",
            problem: "act before reset".into(),
        })?;
        self.observer.observe(obs)?;
        let feats = self
            .backbones
            .encode_frames(&[self.observer.step_obs(obs)])?;
        let logits = self.model.step(
            state,
            &feats,
            self.observer.map_tokens(),
            &[self.prev_action],
        )?;
        Ok(logits[0])
    }

    /// The greedy action for `obs`.
    ///
    /// # Errors
    /// As [`LearnedPolicy::logits`].
    pub fn try_act(&mut self, obs: &Observations) -> Result<Action, AgentError> {
        let logits = self.logits(obs)?;
        let best = argmax(&logits);
        self.prev_action = 1 + best as u8;
        Ok(Action::from_index(best).unwrap_or(Action::Stop))
    }

    /// The running semantic map, for pictures.
    pub fn observer(&self) -> &Observer {
        &self.observer
    }
}

impl Policy for LearnedPolicy {
    fn sensors(&self) -> SensorSet {
        SensorSet {
            rgb: true,
            depth: true,
            semantic: self.model.config().uses_map(),
        }
    }

    fn reset(&mut self, episode: &EpisodeSpec) {
        self.observer.reset(&episode.start);
        self.prev_action = 0;
        self.episode_id = Some(episode.episode_id);
        self.state = match self.model.begin(&[&episode.instruction_tokens]) {
            Ok(mut s) => {
                if self.step_encoding_held {
                    s.hold_step_encoding();
                }
                Some(s)
            }
            Err(e) => {
                eprintln!("episode {}: {e}; the agent stops", episode.episode_id);
                None
            }
        };
    }

    /// The greedy action; an observation the model cannot read (which the factory's checks
    /// rule out) is reported on stderr and ends the episode with STOP.
    fn act(&mut self, observations: &Observations) -> Action {
        if self.state.is_none() {
            return Action::Stop;
        }
        self.try_act(observations).unwrap_or_else(|e| {
            eprintln!(
                "episode {}: {e}; the agent stops",
                self.episode_id.unwrap_or_default()
            );
            self.state = None;
            Action::Stop
        })
    }
}

/// The index of the largest logit (the first of equals).
pub(crate) fn argmax(logits: &[f32; 4]) -> usize {
    (1..4).fold(0, |best, i| if logits[i] > logits[best] { i } else { best })
}
