//! The instruction-shuffling control (beyond the paper): every episode of a split keeps its
//! start, goal and reference path but gets the instruction of an episode on another path. An
//! agent that follows language should fail on such a split; one that reaches its goals as
//! often as on the real split is not reading the instructions.

use sasra_data::Dataset;
use sasra_scene::Rng;

use crate::EpisodesError;

/// Gives each episode of `dataset` the instruction (text and tokens) of another episode whose
/// `trajectory_id` differs from its own: a seeded permutation (Fisher-Yates with
/// [`Rng::new`]`(seed)`), then each episode left with an instruction of its own path swaps with
/// the first later (then earlier) episode for which the swap leaves both on other paths. Same
/// seed, same result.
///
/// # Errors
/// [`EpisodesError::CannotShuffle`] when no such assignment is found (a split of one path).
pub fn shuffle_instructions(dataset: &mut Dataset, seed: u64) -> Result<(), EpisodesError> {
    let eps = &mut dataset.episodes;
    let n = eps.len();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed);
    for i in (1..n).rev() {
        let j = rng.range_usize(0, i + 1);
        perm.swap(i, j);
    }
    let traj: Vec<u64> = eps.iter().map(|e| e.trajectory_id).collect();
    for i in 0..n {
        if traj[perm[i]] != traj[i] {
            continue;
        }
        // Swapping with j gives i the instruction of perm[j] and j that of perm[i].
        let partner = (i + 1..n)
            .chain(0..i)
            .find(|&j| traj[perm[j]] != traj[i] && traj[perm[i]] != traj[j]);
        match partner {
            Some(j) => perm.swap(i, j),
            None => {
                return Err(EpisodesError::CannotShuffle {
                    episode_id: eps[i].episode_id,
                })
            }
        }
    }
    let instructions: Vec<_> = eps.iter().map(|e| e.instruction.clone()).collect();
    for (e, &from) in eps.iter_mut().zip(&perm) {
        e.instruction = instructions[from].clone();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sasra_data::{Episode, Instruction, Vocab};

    fn split(paths: &[u64]) -> Dataset {
        let episodes = paths
            .iter()
            .enumerate()
            .map(|(i, &t)| Episode {
                episode_id: i as u64,
                trajectory_id: t,
                scene_id: "s".into(),
                start_position: [0.0; 3],
                start_rotation: [0.0, 0.0, 0.0, 1.0],
                info: None,
                goals: None,
                instruction: Instruction {
                    instruction_text: format!("instruction {i}"),
                    instruction_tokens: vec![i as u32],
                },
                reference_path: None,
            })
            .collect();
        Dataset {
            episodes,
            instruction_vocab: Vocab::new(vec!["<pad>".into(), "<unk>".into()]).unwrap(),
        }
    }

    #[test]
    fn every_episode_gets_another_paths_instruction_once() {
        // Three instructions per path, as R2R has.
        let paths: Vec<u64> = (0..30).map(|i| i / 3).collect();
        let mut d = split(&paths);
        shuffle_instructions(&mut d, 7).unwrap();
        let mut used = std::collections::BTreeSet::new();
        for e in &d.episodes {
            let from = e.instruction.instruction_tokens[0] as usize;
            assert_ne!(paths[from], e.trajectory_id, "episode {}", e.episode_id);
            assert_eq!(
                e.instruction.instruction_text,
                format!("instruction {from}")
            );
            assert!(used.insert(from), "instruction {from} given twice");
        }
        let mut again = split(&paths);
        shuffle_instructions(&mut again, 7).unwrap();
        assert_eq!(again.episodes, d.episodes, "same seed, same shuffle");
        let mut other = split(&paths);
        shuffle_instructions(&mut other, 8).unwrap();
        assert_ne!(other.episodes, d.episodes);
    }

    #[test]
    fn a_split_of_one_path_cannot_be_shuffled() {
        let mut d = split(&[4, 4, 4]);
        let err = shuffle_instructions(&mut d, 0).unwrap_err().to_string();
        assert!(
            err.contains("episode 0") && err.contains("one path"),
            "{err}"
        );
    }
}
