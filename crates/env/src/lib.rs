//! The VLN-CE environment: an episode is reset, the agent acts, the environment answers with
//! observations, until STOP or the action cap (SPEC section 2).
//!
//! The loop from an agent's action back to the environment closes through [`Policy`], which
//! this crate defines and agents implement: nothing here depends on a model.

mod config;
mod env;
mod episode;
mod error;
mod rollout;
mod world;

pub use config::{EnvConfig, SensorSet};
pub use env::{Env, Observations, StepResult};
pub use episode::EpisodeSpec;
pub use error::EnvError;
pub use rollout::{rollout, EpisodeRecord, ExpertPolicy, Policy, WithSensors};
pub use sasra_nav::Action;
pub use world::World;
