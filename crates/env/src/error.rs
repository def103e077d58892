use glam::Vec3;

/// Why the environment refused a request.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("episode {episode_id}: the start position {position} is not on the navigable space")]
    StartNotNavigable { episode_id: u64, position: Vec3 },
    #[error("episode {episode_id}: the goal {position} cannot be reached from the start")]
    GoalUnreachable { episode_id: u64, position: Vec3 },
    #[error("step called before reset")]
    NotReset,
    #[error("step called after the episode ended")]
    EpisodeOver,
    #[error(transparent)]
    Nav(#[from] sasra_nav::NavError),
}
