//! The paper's experiments (SPEC section 11): what `sasra reproduce` runs and how it reports.
//!
//! - [`scale`]: the three scales (smoke, small, paper): benchmark, model preset, protocol
//!   settings and evaluation subsets.
//! - [`plan`]: the agents of Tables 1 and 2 (every model by teacher forcing and by DAgger, the
//!   ablations, the blind agents) with the paper's own figures.
//! - [`stats`]: bootstrap intervals over episodes and seeds, and paired differences (the
//!   `sasra-stats` crate, re-exported).
//! - [`report`]: the tables, the paired tests of the paper's claims and the controls, as
//!   Markdown, CSV and JSON.

pub mod plan;
pub mod report;
pub mod scale;
/// The statistics live in their own crate, which pretraining uses too.
pub use sasra_stats as stats;

pub use plan::{Agent, Arm, Phase, ARMS};
pub use report::{Report, Results};
pub use scale::{PretrainScale, Scale, ScaleConfig};
pub use stats::{bootstrap, bootstrap_statistic, paired, Interval, Verdict};
