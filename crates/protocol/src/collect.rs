//! DAgger's data (SPEC section 9): the current policy in the loop, the expert as the label.

use sasra_agent::{progress_target, Observer};
use sasra_env::{Action, Env, EnvConfig, EpisodeSpec, World};
use sasra_map::MapConfig;
use sasra_model::{Backbones, EpisodeData, FrameFeatures, Model};
use sasra_scene::Rng;
use std::sync::Arc;

use crate::ProtocolError;

/// Walks one episode with the DAgger mix: at each step the model is stepped (its recurrent
/// state follows what was executed), then the expert's action is executed with probability
/// `beta` and otherwise an action sampled from the model's softmax. Every step records the
/// inputs the model saw, the action executed before it, and the expert's action from where
/// the agent actually is (the label). The episode ends when the executed action is STOP, at
/// the environment's cap, or at the model's `max_steps`.
///
/// `env` must carry the model's cameras ([`sasra_agent::env_config_for`]); `rng` decides the
/// mix and the samples (one draw for the mix, one more for a sample, per step).
///
/// # Errors
/// The environment refuses the episode, or the observations do not fit the model.
#[allow(clippy::too_many_arguments)]
pub fn collect_dagger_episode(
    world: &Arc<World>,
    env: &EnvConfig,
    spec: &EpisodeSpec,
    model: &Model,
    map: &MapConfig,
    backbones: &Backbones,
    beta: f64,
    rng: &mut Rng,
) -> Result<EpisodeData, ProtocolError> {
    let fail = |source| sasra_agent::AgentError::Env {
        episode_id: spec.episode_id,
        source,
    };
    let cfg = model.config();
    let mut environment = Env::new(Arc::clone(world), env.clone());
    let mut observer = Observer::new(cfg, map, env)?;
    observer.reset(&spec.start);
    let mut obs = environment.reset(spec).map_err(fail)?;
    let mut state = model.begin(&[&spec.instruction_tokens])?;
    let (mut parts, mut maps) = (Vec::new(), Vec::new());
    let (mut prev_actions, mut expert_actions) = (Vec::new(), Vec::new());
    let mut progress = Vec::new();
    let start_m = environment.distance_to_goal_m().unwrap_or(f32::INFINITY);
    let mut prev = 0u8;
    let limit = cfg.max_steps.min(env.max_steps);
    loop {
        observer.observe(&obs)?;
        progress.push(progress_target(
            start_m,
            environment.distance_to_goal_m().unwrap_or(f32::INFINITY),
        ));
        let feats = backbones.encode_frames(&[observer.step_obs(&obs)])?;
        let logits = model.step(&mut state, &feats, observer.map_tokens(), &[prev])?[0];
        let expert = obs.expert_action.index() as u8;
        let executed = if rng.chance(beta) {
            expert
        } else {
            sample_action(&logits, rng)
        };
        maps.extend_from_slice(observer.map_tokens());
        parts.push(feats);
        prev_actions.push(prev);
        expert_actions.push(expert);
        prev = 1 + executed;
        let action = Action::from_index(executed as usize).unwrap_or(Action::Stop);
        let next = environment.step(action).map_err(fail)?;
        if next.done || expert_actions.len() >= limit {
            break;
        }
        obs = next.observations;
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

/// An action drawn from the softmax of `logits` with one draw of `rng` (inverse CDF, in action
/// order; a draw past the rounding of the last bin gives the last action).
pub fn sample_action(logits: &[f32; 4], rng: &mut Rng) -> u8 {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let e: Vec<f64> = logits.iter().map(|&l| f64::from(l - max).exp()).collect();
    let total: f64 = e.iter().sum();
    let u = rng.next_f64() * total;
    let mut acc = 0.0;
    for (i, p) in e.iter().enumerate() {
        acc += p;
        if u < acc {
            return i as u8;
        }
    }
    3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_follow_the_softmax() {
        let logits = [0.0f32, 2.0, -1.0, 1.0];
        let e: Vec<f64> = logits.iter().map(|&l| f64::from(l).exp()).collect();
        let total: f64 = e.iter().sum();
        let mut rng = Rng::new(7);
        let mut counts = [0usize; 4];
        let n = 40_000;
        for _ in 0..n {
            counts[sample_action(&logits, &mut rng) as usize] += 1;
        }
        for i in 0..4 {
            let p = e[i] / total;
            let got = counts[i] as f64 / n as f64;
            // 5 standard errors.
            let se = (p * (1.0 - p) / n as f64).sqrt();
            assert!((got - p).abs() < 5.0 * se, "action {i}: {got} vs {p}");
        }
    }

    #[test]
    fn a_certain_logit_always_wins() {
        let mut rng = Rng::new(1);
        for _ in 0..100 {
            assert_eq!(sample_action(&[-100.0, -100.0, 50.0, -100.0], &mut rng), 2);
        }
    }
}
