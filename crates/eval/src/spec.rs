//! VLN-CE episodes to what the environment runs.

use glam::Vec3;
use sasra_data::Episode;
use sasra_env::EpisodeSpec;
use sasra_scene::geom::quat_from_xyzw;
use sasra_scene::Pose;

use crate::EvalError;

/// The environment's view of an episode: start pose from `start_position` and
/// `start_rotation` (`[x, y, z, w]`), goal `goals[0].position`.
///
/// # Errors
/// [`EvalError::NoGoal`] for an episode without goals (a test split), and
/// [`EvalError::Rotation`] for an unusable rotation; both name the episode.
pub fn episode_spec(ep: &Episode) -> Result<EpisodeSpec, EvalError> {
    let episode_id = ep.episode_id;
    let goal = ep
        .goals
        .as_ref()
        .and_then(|g| g.first())
        .ok_or(EvalError::NoGoal { episode_id })?;
    let r = ep.start_rotation.map(|c| c as f32);
    let rotation =
        quat_from_xyzw(r).map_err(|source| EvalError::Rotation { episode_id, source })?;
    Ok(EpisodeSpec {
        episode_id,
        scene_id: ep.scene_id.clone(),
        start: Pose {
            position: vec3(ep.start_position),
            rotation,
        },
        goal: vec3(goal.position),
        instruction_tokens: ep.instruction.instruction_tokens.clone(),
        instruction_text: ep.instruction.instruction_text.clone(),
    })
}

fn vec3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}
