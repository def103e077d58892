//! Learned agents in the world (SPEC sections 6, 7 and 9): what stands between the environment
//! and the model.
//!
//! - [`Observer`] turns each step's observations into the model's inputs: the semantic map
//!   ([`sasra_map`]) accumulated over the episode and cropped around the agent, and the frames
//!   for the frozen backbones.
//! - [`LearnedPolicy`] steps a model one action at a time (its recurrent state and decoder
//!   history carried between steps) and [`LearnedAgent`] makes one per episode for
//!   `sasra eval` ([`sasra_eval::AgentFactory`]).
//! - [`LearnedBatchPolicy`] steps many episodes at once, one model call per step for all of
//!   them, for `sasra eval --batch N` ([`sasra_eval::BatchAgentFactory`], which
//!   [`LearnedAgent`] implements too).
//! - [`collect_teacher_forcing`] walks the expert through episodes and records what the model
//!   needs to imitate it; [`train`] runs teacher forcing and writes a checkpoint.
//!
//! This and `sasra-model` are the only crates that compile the tensor framework.

mod batch;
mod collect;
mod error;
mod observe;
mod policy;
mod train;

pub use batch::LearnedBatchPolicy;
pub use collect::{collect_episode, collect_teacher_forcing, progress_target};
pub use error::AgentError;
pub use observe::{env_config_for, map_config_for, Observer};
pub use policy::{LearnedAgent, LearnedPolicy, BACKBONES_FILE};
pub use train::{train, Progress, TrainOptions, TrainReport, TRAIN_LOG_FILE};
