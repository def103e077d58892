//! The episode file `{split}.json.gz`: its types, field for field as VLN-CE names them.
//!
//! VLN-CE builds its episodes with `VLNEpisode(**episode)` (an attrs class), so an unknown key
//! is an error there; here too (`deny_unknown_fields`), which also means a round trip cannot drop
//! a field silently. `info` is a free dictionary in habitat, so its unknown keys are kept.

use serde::{Deserialize, Serialize};

use crate::vocab::Vocab;

/// A whole `{split}.json.gz`: the episodes and the vocabulary their tokens index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dataset {
    /// The episodes, in file order.
    pub episodes: Vec<Episode>,
    /// The vocabulary `instruction_tokens` index into.
    pub instruction_vocab: Vocab,
}

/// One navigation episode. Fields are in the order VLN-CE writes them, so our output matches
/// theirs byte for byte.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Episode {
    /// Unique within a split (an integer in the file; ground truth keys it as a string).
    pub episode_id: u64,
    /// The R2R path this episode walks; three instructions share one.
    pub trajectory_id: u64,
    /// The scene mesh, relative to the scenes directory (`mp3d/<scan>/<scan>.glb`).
    pub scene_id: String,
    /// Start position in the scene's frame, metres, y up.
    pub start_position: [f64; 3],
    /// Start orientation as a quaternion `[x, y, z, w]`.
    pub start_rotation: [f64; 4],
    /// Per-episode facts; absent in the test split, which hides the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub info: Option<EpisodeInfo>,
    /// Where the episode ends; absent in the test split.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goals: Option<Vec<Goal>>,
    /// The natural-language instruction and its tokens.
    pub instruction: Instruction,
    /// The R2R reference path's nodes, start to goal, metres; absent in the test split.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_path: Option<Vec<[f64; 3]>>,
}

/// The `info` dictionary of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeInfo {
    /// Shortest-path distance from start to goal on the navmesh, metres.
    pub geodesic_distance: f64,
    /// Any other keys, kept as they were so a round trip preserves them.
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// A goal: success means stopping within `radius` of `position` (VLN-CE uses 3 m for R2R).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// Goal position, metres.
    pub position: [f64; 3],
    /// Success radius, metres.
    pub radius: f64,
}

/// An instruction as VLN-CE stores it: the text and its vocabulary indices, padded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instruction {
    /// The instruction as the annotator wrote it.
    pub instruction_text: String,
    /// Indices into the vocabulary, padded with PAD (0) to 200 in the real files.
    pub instruction_tokens: Vec<u32>,
}
