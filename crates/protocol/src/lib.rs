//! The paper's training protocol (SPEC section 9; the paper's section 4), as a run directory
//! that survives being killed.
//!
//! - [`FeatureStore`]: every collected trajectory (frozen backbones' outputs in fp16, the map
//!   tokens bit-packed, actions, labels, instruction, and where it came from) in an embedded
//!   transactional database (redb), committed in batches.
//! - [`collect_dagger_episode`]: DAgger's mixing: each step executes the expert's action with
//!   probability beta, else an action sampled from the current policy; the label is always the
//!   expert's action from where the agent is.
//! - [`run`]: teacher forcing in epochs with the cyclical LR and early stopping on val_seen,
//!   then DAgger rounds over the aggregated store; every unit of work (a committed batch of
//!   trajectories, an epoch's checkpoint, a validation) is committed before the next begins,
//!   and a re-run of the same command continues from the last one, ending with the same bytes.

mod collect;
pub mod config;
mod early_stop;
mod error;
pub mod record;
mod run;
mod store;

pub use collect::{collect_dagger_episode, sample_action};
pub use config::{BenchIdentity, ProtocolConfig, Regime, RunConfig};
pub use error::ProtocolError;
pub use record::Trajectory;
pub use run::{
    observation_identity, run, write_split_subset, PartialEpoch, Progress, RunOptions, RunReport,
    RunState, Stage, CHECKPOINTS_DIR, LOG_FILE, RESULTS_FILE, RUN_FILE, STATE_FILE, STORE_FILE,
};
pub use store::{FeatureStore, StoreStats, TrajKey};
