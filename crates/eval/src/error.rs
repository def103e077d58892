//! The crate's one error type: each variant names the file, the episode or the scene.

use std::path::PathBuf;

/// Why an evaluation could not run or finish.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// An episode file or ground-truth file could not be read.
    #[error(transparent)]
    Data(#[from] sasra_data::DataError),
    /// The ground-truth file the split needs for nDTW is not there.
    #[error(
        "ground-truth file {} not found; nDTW needs the expert's locations \
         (expected `{{split}}_gt.json.gz` beside the split, or pass its path)",
        path.display()
    )]
    GroundTruthMissing { path: PathBuf },
    /// The ground-truth file has no entry for an episode of the split.
    #[error("episode {episode_id}: no entry in the ground-truth file {}", path.display())]
    GroundTruthEntryMissing { episode_id: u64, path: PathBuf },
    /// An episode has no goal (a test split hides them); it cannot be scored.
    #[error("episode {episode_id}: has no goals; evaluation needs `goals[0].position`")]
    NoGoal { episode_id: u64 },
    /// The start rotation is not a usable quaternion.
    #[error("episode {episode_id}: start_rotation: {source}")]
    Rotation {
        episode_id: u64,
        source: sasra_scene::geom::RotationError,
    },
    /// A scene could not be found, read or made navigable.
    #[error("scene `{scene_id}` (first needed by episode {episode_id}): {problem}")]
    Scene {
        scene_id: String,
        episode_id: u64,
        problem: String,
    },
    /// The environment refused an episode.
    #[error("episode {episode_id}: {source}")]
    Env {
        episode_id: u64,
        source: sasra_env::EnvError,
    },
    /// A metric could not be computed.
    #[error("episode {episode_id}: metrics: {source}")]
    Metrics {
        episode_id: u64,
        source: sasra_metrics::MetricsError,
    },
    /// The split has no episodes.
    #[error("the split {} has no episodes", path.display())]
    NoEpisodes { path: PathBuf },
    /// An agent name that is not one of ours.
    #[error("unknown agent `{name}`; expected one of random, forward, oracle")]
    UnknownAgent { name: String },
    /// A (learned) agent that could not be made.
    #[error("agent {name}: {problem}")]
    Agent { name: String, problem: String },
    /// A batch size that holds no episode.
    #[error("batch size {batch}: a batch holds at least one episode")]
    BatchSize { batch: usize },
    /// The output directory holds a run with other options.
    #[error(
        "{} holds a run with other options ({stored}); this run asks for {requested}. \
         Use another output directory, or delete it to start over",
        dir.display()
    )]
    OptionsChanged {
        dir: PathBuf,
        stored: String,
        requested: String,
    },
    /// A finished line of the partial results could not be read.
    #[error("{}: line {line}: {problem}; delete the file to start over", path.display())]
    PartialLine {
        path: PathBuf,
        line: usize,
        problem: String,
    },
    /// A line of an `episodes.jsonl` that is not an evaluated episode.
    #[error("{}: line {line}: not an evaluated episode: {problem}", path.display())]
    EpisodeLine {
        path: PathBuf,
        line: usize,
        problem: String,
    },
    /// A part of a sharded evaluation that cannot be merged with the others.
    #[error("merging {}: {problem}", part.display())]
    Merge { part: PathBuf, problem: String },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl EvalError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> EvalError {
        let path = path.into();
        move |source| EvalError::Io { path, source }
    }
}
