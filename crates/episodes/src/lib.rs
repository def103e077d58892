//! The benchmark generator: seeded procedural houses, sampled start-goal paths with the
//! expert's ground truth, a rule-based speaker that writes three instructions per path, and
//! the VLN-CE episode files (`{split}.json.gz`, `{split}_gt.json.gz`) for train, val_seen and
//! val_unseen.
//!
//! Same seed, same bytes: every house draws from its own [`sasra_scene::Rng::derive`] stream
//! and the splits are assembled in house order, whatever the number of threads.

mod benchmark;
mod error;
mod preset;
mod reduce;
mod sample;
mod shuffle;
pub mod speaker;
mod vocab;

pub use benchmark::{generate_benchmark, BenchmarkSummary, SplitSummary, SPLITS};
pub use error::EpisodesError;
pub use preset::{Preset, PresetConfig};
pub use reduce::reference_points;
pub use sample::{sample_paths, PathSample};
pub use shuffle::shuffle_instructions;
pub use vocab::{vocab, VOCAB_WORDS};
