//! The figures that say whether a benchmark looks like R2R-CE: how many episodes over how many
//! scenes, how far they go, how long their instructions and expert paths are, and how well the
//! vocabulary covers the words.

use crate::{Dataset, GroundTruthMap, PAD_INDEX, UNK_INDEX};
use serde::Serialize;
use std::collections::BTreeSet;

/// Mean, spread and range of one quantity over the episodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
}

impl Summary {
    /// `None` for no values. `std` is the population standard deviation (numpy's default).
    ///
    /// ```
    /// let s = sasra_data::Summary::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
    /// assert_eq!((s.mean, s.min, s.max), (2.5, 1.0, 4.0));
    /// assert!((s.std - 1.118033988749895).abs() < 1e-12);
    /// ```
    pub fn of(values: &[f64]) -> Option<Summary> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
        Some(Summary {
            mean,
            std: var.sqrt(),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The expert's actions over a split's ground truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActionStats {
    /// Actions per episode, STOP included.
    pub per_episode: Summary,
    pub stop: usize,
    pub forward: usize,
    pub left: usize,
    pub right: usize,
}

/// What `sasra data stats` prints for one split.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitStats {
    pub episodes: usize,
    pub scenes: usize,
    /// Paths (`trajectory_id`s); R2R gives each three instructions.
    pub paths: usize,
    /// `info.geodesic_distance` (m); absent in the test split.
    pub geodesic_distance_m: Option<Summary>,
    /// Points of `reference_path`, start and goal included.
    pub reference_path_points: Option<Summary>,
    /// Words of `instruction_text`, split on whitespace.
    pub instruction_words: Option<Summary>,
    /// Tokens that are neither PAD nor UNK, over all tokens that are not PAD.
    pub known_token_fraction: f64,
    /// Distinct vocabulary words the instructions use, over the vocabulary's size.
    pub vocab_used_fraction: f64,
    /// Distinct vocabulary words (tokens other than PAD and UNK) the instructions use.
    pub distinct_words: usize,
    /// The expert's actions, when the ground truth is at hand.
    pub expert_actions: Option<ActionStats>,
}

/// The statistics of `dataset`, and of its ground truth when given.
pub fn split_stats(dataset: &Dataset, ground_truth: Option<&GroundTruthMap>) -> SplitStats {
    let eps = &dataset.episodes;
    let scenes: BTreeSet<&str> = eps.iter().map(|e| e.scene_id.as_str()).collect();
    let paths: BTreeSet<u64> = eps.iter().map(|e| e.trajectory_id).collect();
    let geodesic: Vec<f64> = eps
        .iter()
        .filter_map(|e| e.info.as_ref().map(|i| i.geodesic_distance))
        .collect();
    let points: Vec<f64> = eps
        .iter()
        .filter_map(|e| e.reference_path.as_ref().map(|p| p.len() as f64))
        .collect();
    let words: Vec<f64> = eps
        .iter()
        .map(|e| e.instruction.instruction_text.split_whitespace().count() as f64)
        .collect();
    let (known, distinct) = token_coverage(dataset);
    let vocab = dataset.instruction_vocab.word_list.len().max(1);
    SplitStats {
        episodes: eps.len(),
        scenes: scenes.len(),
        paths: paths.len(),
        geodesic_distance_m: Summary::of(&geodesic),
        reference_path_points: Summary::of(&points),
        instruction_words: Summary::of(&words),
        known_token_fraction: known,
        vocab_used_fraction: distinct as f64 / vocab as f64,
        distinct_words: distinct,
        expert_actions: ground_truth.and_then(action_stats),
    }
}

/// The fraction of tokens that are known words, and how many distinct known words there are.
fn token_coverage(dataset: &Dataset) -> (f64, usize) {
    let (mut tokens, mut unknown) = (0usize, 0usize);
    let mut used = BTreeSet::new();
    for e in &dataset.episodes {
        for &t in &e.instruction.instruction_tokens {
            if t == PAD_INDEX {
                continue;
            }
            tokens += 1;
            if t == UNK_INDEX {
                unknown += 1;
            } else {
                used.insert(t);
            }
        }
    }
    let known = if tokens == 0 {
        0.0
    } else {
        (tokens - unknown) as f64 / tokens as f64
    };
    (known, used.len())
}

fn action_stats(gt: &GroundTruthMap) -> Option<ActionStats> {
    let per_episode: Vec<f64> = gt.values().map(|g| g.actions.len() as f64).collect();
    let count = |a: u8| {
        gt.values()
            .flat_map(|g| &g.actions)
            .filter(|x| **x == a)
            .count()
    };
    Some(ActionStats {
        per_episode: Summary::of(&per_episode)?,
        stop: count(crate::ACTION_STOP),
        forward: count(crate::ACTION_MOVE_FORWARD),
        left: count(crate::ACTION_TURN_LEFT),
        right: count(crate::ACTION_TURN_RIGHT),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Episode, Instruction, Vocab};

    fn episode(id: u64, text: &str, vocab: &Vocab) -> Episode {
        Episode {
            episode_id: id,
            trajectory_id: id,
            scene_id: "s".into(),
            start_position: [0.0; 3],
            start_rotation: [0.0, 0.0, 0.0, 1.0],
            info: None,
            goals: None,
            instruction: Instruction {
                instruction_text: text.into(),
                instruction_tokens: vocab.tokenize(text),
            },
            reference_path: None,
        }
    }

    /// "go left." and "go go right now." use go, left, right and "." (now is not a word of the
    /// vocabulary): four distinct words, of lengths 2 and 4 words.
    #[test]
    fn distinct_words_and_lengths_are_counted() {
        let words = ["<pad>", "<unk>", "go", "left", "right", ".", "back"];
        let vocab = Vocab::new(words.map(String::from).to_vec()).unwrap();
        let dataset = Dataset {
            episodes: vec![
                episode(1, "go left.", &vocab),
                episode(2, "go go right now.", &vocab),
            ],
            instruction_vocab: vocab,
        };
        let s = split_stats(&dataset, None);
        assert_eq!(s.distinct_words, 4);
        assert!((s.vocab_used_fraction - 4.0 / 7.0).abs() < 1e-12);
        let w = s.instruction_words.unwrap();
        assert_eq!((w.mean, w.std, w.min, w.max), (3.0, 1.0, 2.0, 4.0));
        assert!((s.known_token_fraction - 7.0 / 8.0).abs() < 1e-12);
    }
}
