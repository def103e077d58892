//! Teacher forcing's data: the expert walks each episode, and every step records what the
//! model will read there (backbone features, the map crop, the previous action) and the
//! expert's action as the label (SPEC section 9).

use rayon::prelude::*;
use sasra_env::{Env, EnvConfig, EpisodeSpec, World};
use sasra_map::MapConfig;
use sasra_model::{Backbones, EpisodeData, FrameFeatures, ModelConfig, StepObs};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use crate::{AgentError, Observer};

/// Frames sent through the backbones at once.
const ENCODE_CHUNK: usize = 32;

/// Walks the expert through one episode under `env` (whose cameras must be the model's, see
/// [`crate::env_config_for`]) and records it for training: at step t the features and map the
/// agent sees, the action it took before (0 at the start), and the expert's action.
///
/// # Errors
/// The environment refuses the episode, or the observations do not fit the model.
pub fn collect_episode(
    world: &Arc<World>,
    env: &EnvConfig,
    spec: &EpisodeSpec,
    model: &ModelConfig,
    map: &MapConfig,
    backbones: &Backbones,
) -> Result<EpisodeData, AgentError> {
    let fail = |source| AgentError::Env {
        episode_id: spec.episode_id,
        source,
    };
    let mut environment = Env::new(Arc::clone(world), env.clone());
    let mut observer = Observer::new(model, map, env)?;
    observer.reset(&spec.start);
    let mut obs = environment.reset(spec).map_err(fail)?;
    let (mut frames, mut maps) = (Vec::new(), Vec::new());
    let (mut prev_actions, mut expert_actions) = (Vec::new(), Vec::new());
    let mut progress = Vec::new();
    let start_m = environment.distance_to_goal_m().unwrap_or(f32::INFINITY);
    let mut prev = 0u8;
    let limit = model.max_steps.min(env.max_steps);
    loop {
        observer.observe(&obs)?;
        maps.extend_from_slice(observer.map_tokens());
        progress.push(progress_target(
            start_m,
            environment.distance_to_goal_m().unwrap_or(f32::INFINITY),
        ));
        let action = obs.expert_action;
        prev_actions.push(prev);
        expert_actions.push(action.index() as u8);
        prev = 1 + action.index() as u8;
        let next = environment.step(action).map_err(fail)?;
        frames.push(obs);
        if next.done || expert_actions.len() >= limit {
            break;
        }
        obs = next.observations;
    }
    let mut parts = Vec::new();
    for chunk in frames.chunks(ENCODE_CHUNK) {
        let views: Vec<StepObs> = chunk
            .iter()
            .map(|o| StepObs {
                rgb: &o.rgb,
                depth: &o.depth,
                map: &[],
            })
            .collect();
        parts.push(backbones.encode_frames(&views)?);
    }
    Ok(EpisodeData {
        instruction: spec.instruction_tokens.clone(),
        features: FrameFeatures::concat(&parts),
        maps,
        prev_actions,
        expert_actions,
        progress,
    })
}

/// The progress monitor's target at a step, as VLN-CE's `VLNOracleProgressSensor` gives it:
/// `(d_0 - d_t) / d_0`, `d_0` the geodesic distance from the start to the goal and `d_t` from
/// where the agent is now (1 at the goal, 0 at the start, negative farther away than the
/// start); 0 where `d_t` is not finite (VLN-CE's guard), or `d_0` is not a positive finite
/// distance.
///
/// ```
/// assert_eq!(sasra_agent::progress_target(8.0, 2.0), 0.75);
/// assert_eq!(sasra_agent::progress_target(8.0, 10.0), -0.25);
/// assert_eq!(sasra_agent::progress_target(8.0, f32::INFINITY), 0.0);
/// assert_eq!(sasra_agent::progress_target(0.0, 0.0), 0.0);
/// ```
pub fn progress_target(start_m: f32, now_m: f32) -> f32 {
    if !(now_m.is_finite() && start_m.is_finite() && start_m > 0.0) {
        return 0.0;
    }
    (start_m - now_m) / start_m
}

/// [`collect_episode`] for every spec, in parallel, in the order given; `worlds` holds each
/// spec's scene by `scene_id`. `progress(done, total)` is called as episodes finish.
///
/// # Errors
/// The first episode that fails, by its id.
pub fn collect_teacher_forcing(
    specs: &[EpisodeSpec],
    worlds: &BTreeMap<String, Arc<World>>,
    env: &EnvConfig,
    model: &ModelConfig,
    map: &MapConfig,
    backbones: &Backbones,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<EpisodeData>, AgentError> {
    let done = AtomicUsize::new(0);
    specs
        .par_iter()
        .map(|spec| {
            let world = worlds
                .get(&spec.scene_id)
                .ok_or_else(|| AgentError::Scene {
                    scene_id: spec.scene_id.clone(),
                    episode_id: spec.episode_id,
                    problem: "not loaded".into(),
                })?;
            let data = collect_episode(world, env, spec, model, map, backbones)?;
            progress(done.fetch_add(1, Ordering::SeqCst) + 1, specs.len());
            Ok(data)
        })
        .collect()
}
