//! The expert file `{split}_gt.json.gz`: per episode, the expert's actions and positions.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Habitat's STOP action.
pub const ACTION_STOP: u8 = 0;
/// Habitat's MOVE_FORWARD action (0.25 m in VLN-CE).
pub const ACTION_MOVE_FORWARD: u8 = 1;
/// Habitat's TURN_LEFT action (15 degrees in VLN-CE).
pub const ACTION_TURN_LEFT: u8 = 2;
/// Habitat's TURN_RIGHT action.
pub const ACTION_TURN_RIGHT: u8 = 3;

/// The expert trajectory of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundTruth {
    /// The expert's positions, metres: the start, then one after each forward step.
    pub locations: Vec<[f64; 3]>,
    /// The expert's actions, `ACTION_*`, ending with STOP.
    pub actions: Vec<u8>,
    /// How many of `actions` are MOVE_FORWARD.
    pub forward_steps: u32,
}

/// A whole `{split}_gt.json.gz`, keyed by `episode_id`. The file keys by the id as a string in
/// no particular order; a `BTreeMap` gives lookups by the integer and a deterministic output.
pub type GroundTruthMap = BTreeMap<u64, GroundTruth>;
