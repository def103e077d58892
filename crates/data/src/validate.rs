//! The invariants a file must meet beyond parsing: what a simulator needs to run an episode, and
//! what catches a file written wrong (a NaN, a token past the vocabulary, an id given twice).

use std::collections::BTreeMap;

use crate::episode::{Dataset, Episode, Goal};
use crate::error::{DataError, Location};
use crate::ground_truth::{GroundTruth, GroundTruthMap, ACTION_MOVE_FORWARD, ACTION_TURN_RIGHT};

/// No Matterport3D house is wider than this; a larger coordinate is a unit or a parse mistake.
pub const MAX_COORDINATE_M: f64 = 1e4;

type Check = Result<(), DataError>;

/// Checks a dataset: the vocabulary agrees with itself, episode ids are distinct, coordinates
/// are finite and within [`MAX_COORDINATE_M`], rotations are non-zero quaternions, goal radii
/// positive, and every token indexes the vocabulary. [`crate::read_dataset`] runs it.
///
/// # Errors
/// [`DataError::Invalid`] naming the episode and field of the first problem.
pub fn validate(dataset: &Dataset) -> Check {
    dataset.instruction_vocab.check()?;
    let num_vocab = dataset.instruction_vocab.num_vocab;
    let mut first_index = BTreeMap::new();
    for (index, episode) in dataset.episodes.iter().enumerate() {
        let at = Location::Episode {
            index,
            id: Some(episode.episode_id),
        };
        if let Some(earlier) = first_index.insert(episode.episode_id, index) {
            let problem = format!(
                "repeats the id of the episode at index {earlier}; expected each episode_id once"
            );
            return Err(DataError::invalid(at, "episode_id", problem));
        }
        validate_episode(episode, num_vocab, &at)?;
    }
    Ok(())
}

fn validate_episode(episode: &Episode, num_vocab: usize, at: &Location) -> Check {
    check_point(at, "start_position", &episode.start_position)?;
    check_rotation(at, &episode.start_rotation)?;
    if let Some(info) = &episode.info {
        check_length(at, "info.geodesic_distance", info.geodesic_distance)?;
    }
    for (i, goal) in episode.goals.iter().flatten().enumerate() {
        check_goal(at, i, goal)?;
    }
    for (i, point) in episode.reference_path.iter().flatten().enumerate() {
        check_point(at, &format!("reference_path[{i}]"), point)?;
    }
    check_tokens(at, &episode.instruction.instruction_tokens, num_vocab)
}

fn check_goal(at: &Location, i: usize, goal: &Goal) -> Check {
    check_point(at, &format!("goals[{i}].position"), &goal.position)?;
    if goal.radius.is_finite() && goal.radius > 0.0 {
        return Ok(());
    }
    let problem = format!(
        "is {:?}, expected a positive distance in metres (VLN-CE uses 3.0)",
        goal.radius
    );
    Err(DataError::invalid(
        at.clone(),
        format!("goals[{i}].radius"),
        problem,
    ))
}

fn check_point(at: &Location, field: &str, point: &[f64; 3]) -> Check {
    for (axis, &x) in point.iter().enumerate() {
        check_coordinate(at, &format!("{field}[{axis}]"), x)?;
    }
    Ok(())
}

fn check_coordinate(at: &Location, field: &str, x: f64) -> Check {
    if x.is_finite() && x.abs() <= MAX_COORDINATE_M {
        return Ok(());
    }
    let problem = format!("is {x:?}, expected a finite coordinate within ±{MAX_COORDINATE_M} m");
    Err(DataError::invalid(at.clone(), field, problem))
}

fn check_length(at: &Location, field: &str, metres: f64) -> Check {
    if metres.is_finite() && (0.0..=MAX_COORDINATE_M).contains(&metres) {
        return Ok(());
    }
    let problem = format!("is {metres:?}, expected a distance in 0..={MAX_COORDINATE_M} m");
    Err(DataError::invalid(at.clone(), field, problem))
}

fn check_rotation(at: &Location, q: &[f64; 4]) -> Check {
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if norm.is_finite() && norm > 1e-6 {
        return Ok(());
    }
    let problem = format!("{q:?} has norm {norm}, expected a unit quaternion [x, y, z, w]");
    Err(DataError::invalid(at.clone(), "start_rotation", problem))
}

fn check_tokens(at: &Location, tokens: &[u32], num_vocab: usize) -> Check {
    let Some(i) = tokens.iter().position(|&t| t as usize >= num_vocab) else {
        return Ok(());
    };
    let problem = format!(
        "is {}, expected an index below the vocabulary size {num_vocab}",
        tokens[i]
    );
    Err(DataError::invalid(
        at.clone(),
        format!("instruction.instruction_tokens[{i}]"),
        problem,
    ))
}

/// Checks ground truth: positions finite and in range, actions in `0..=3` (STOP, MOVE_FORWARD,
/// TURN_LEFT, TURN_RIGHT), and `forward_steps` equal to the number of MOVE_FORWARD actions.
///
/// # Errors
/// [`DataError::Invalid`] naming the episode key and field of the first problem.
pub fn validate_ground_truth(ground_truth: &GroundTruthMap) -> Check {
    for (id, entry) in ground_truth {
        validate_entry(
            &Location::GroundTruth {
                key: id.to_string(),
            },
            entry,
        )?;
    }
    Ok(())
}

fn validate_entry(at: &Location, entry: &GroundTruth) -> Check {
    for (i, point) in entry.locations.iter().enumerate() {
        check_point(at, &format!("locations[{i}]"), point)?;
    }
    if let Some(i) = entry.actions.iter().position(|&a| a > ACTION_TURN_RIGHT) {
        let problem = format!(
            "is {}, expected 0 (STOP), 1 (MOVE_FORWARD), 2 (TURN_LEFT) or 3 (TURN_RIGHT)",
            entry.actions[i]
        );
        return Err(DataError::invalid(
            at.clone(),
            format!("actions[{i}]"),
            problem,
        ));
    }
    let forward = entry
        .actions
        .iter()
        .filter(|&&a| a == ACTION_MOVE_FORWARD)
        .count();
    if forward == entry.forward_steps as usize {
        return Ok(());
    }
    let problem = format!(
        "is {}, expected {forward}, the number of MOVE_FORWARD (1) actions",
        entry.forward_steps
    );
    Err(DataError::invalid(at.clone(), "forward_steps", problem))
}
