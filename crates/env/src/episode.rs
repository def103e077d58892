use glam::Vec3;
use sasra_scene::Pose;
use serde::{Deserialize, Serialize};

/// What the environment needs to run one episode: where the agent starts, where the goal is,
/// and what it is told. The benchmark's files (VLN-CE format) convert into this.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSpec {
    pub episode_id: u64,
    /// The scene, as named in the episode file.
    pub scene_id: String,
    pub start: Pose,
    pub goal: Vec3,
    /// The instruction's tokens in the VLN-CE vocabulary (padded or not).
    pub instruction_tokens: Vec<u32>,
    pub instruction_text: String,
}
