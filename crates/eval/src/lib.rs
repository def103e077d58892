//! Evaluation on a VLN-CE split: the non-learning agents (Random, Forward-only, the oracle),
//! one agent run over every episode of a split in parallel, and VLN-CE's outputs: the stats
//! JSON (`stats.json`), one line per episode (`episodes.jsonl`) and the leaderboard
//! predictions (`predictions.json`). A killed run resumes from its journal and ends with the
//! same bytes as an uninterrupted one (SPEC sections 8 and 10).
//!
//! Nothing here depends on a model: learned agents come in through [`sasra_env::Policy`]
//! ([`evaluate`], one episode per agent) or [`BatchPolicy`] ([`evaluate_batched`], many
//! episodes side by side, one call of the agent per step for all of them).

mod agents;
mod batch;
mod batched;
mod check;
mod error;
mod evaluate;
mod output;
mod resume;
mod session;
mod shard;
mod spec;

pub use agents::{
    AgentFactory, AgentKind, ForwardAgent, OracleAgent, RandomAgent, FORWARD_STEPS, MAX_TURNS,
    RANDOM_ACTION_PROBS,
};
pub use batch::{BatchAgentFactory, BatchPolicy, PolicyBatch};
pub use batched::evaluate_batched;
pub use check::{check_split, CheckReport, EpisodeCheck, EXPERT_FAILS, PROBLEMS};
pub use error::EvalError;
pub use evaluate::{evaluate, load_worlds, record_metrics, EvalOptions};
pub use output::{
    heading_rad, predictions, read_episodes, EpisodeLine, PredictionStep, EPISODES_FILE,
    PREDICTIONS_FILE, STATS_FILE,
};
pub use resume::{Fingerprint, CONFIG_FILE, PARTIAL_FILE};
pub use session::{OpenSplit, SplitEpisode, StepOutcome, Stepper};
pub use shard::{merge, Shard};
pub use spec::episode_spec;
