//! The VLN-CE episode files, read and written exactly as VLN-CE (Krantz et al.) does:
//! `{split}.json.gz` (episodes and the instruction vocabulary) and `{split}_gt.json.gz` (the
//! expert's actions and positions per episode). A real `R2R_VLNCE_v1-3_preprocessed` file loads
//! unchanged and, written back, gives the same JSON byte for byte (before gzip).
//!
//! Every reader validates what it read ([`validate`], [`validate_ground_truth`]) and every
//! error names the file, the episode and the field. Nothing here depends on the simulator.

mod episode;
mod error;
mod ground_truth;
mod io;
mod pyjson;
mod scene;
mod stats;
mod validate;
mod vocab;

pub use episode::{Dataset, Episode, EpisodeInfo, Goal, Instruction};
pub use error::{DataError, Location};
pub use ground_truth::{
    GroundTruth, GroundTruthMap, ACTION_MOVE_FORWARD, ACTION_STOP, ACTION_TURN_LEFT,
    ACTION_TURN_RIGHT,
};
pub use io::{
    ground_truth_path, parse_dataset, read_dataset, read_ground_truth, write_dataset,
    write_ground_truth,
};
pub use scene::{resolve_scene, resolve_scene_existing, resolve_split};
pub use stats::{split_stats, ActionStats, SplitStats, Summary};
pub use validate::{validate, validate_ground_truth, MAX_COORDINATE_M};
pub use vocab::{
    pad_to, tokenize, Vocab, INSTRUCTION_TOKENS_LEN, PAD_INDEX, PAD_TOKEN, UNK_INDEX, UNK_TOKEN,
};
