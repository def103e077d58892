//! What can go wrong while generating a benchmark.

use std::path::PathBuf;

/// Why a benchmark could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum EpisodesError {
    #[error("invalid preset: {field} = {value}: {reason}")]
    InvalidConfig {
        field: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error("house {seed}: {source}")]
    Nav {
        seed: u64,
        #[source]
        source: sasra_nav::NavError,
    },
    #[error(
        "house {seed}: found only {found} of the {wanted} paths it needs after {attempts} \
         attempts; widen min_geodesic_m..max_geodesic_m or use larger houses"
    )]
    TooFewPaths {
        seed: u64,
        found: usize,
        wanted: usize,
        attempts: usize,
    },
    #[error(
        "episode {episode_id}: no other path's instruction can be given to it (a split of one \
         path cannot be shuffled)"
    )]
    CannotShuffle { episode_id: u64 },
    #[error("cannot create {path}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Scene(#[from] sasra_scene::SceneError),
    #[error(transparent)]
    Data(#[from] sasra_data::DataError),
}
