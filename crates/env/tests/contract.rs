//! VLN-CE's task contract (SPEC section 2) through `Env`: STOP ends the episode, the action cap
//! ends it too, observations come at the configured sizes, bad episodes are refused.

use glam::Vec3;
use sasra_env::{
    rollout, Action, Env, EnvConfig, EnvError, EpisodeSpec, Observations, Policy, SensorSet, World,
};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{Pose, Rng, Scene};
use std::sync::Arc;

fn world(cfg: &EnvConfig) -> Arc<World> {
    let house = generate(9, &GenConfig::default());
    Arc::new(World::build(Scene::from_house(house, "mem"), cfg).unwrap())
}

fn episode(world: &World, seed: u64) -> EpisodeSpec {
    let mut rng = Rng::new(seed);
    EpisodeSpec {
        episode_id: seed,
        scene_id: "house_9".into(),
        start: Pose::from_yaw(world.grid.sample_navigable(&mut rng), 0.3),
        goal: world.grid.sample_navigable(&mut rng),
        instruction_tokens: vec![5, 6, 7],
        instruction_text: "walk".into(),
    }
}

/// Turns left forever.
struct Spinner;

impl Policy for Spinner {
    fn sensors(&self) -> SensorSet {
        SensorSet::NONE
    }
    fn reset(&mut self, _: &EpisodeSpec) {}
    fn act(&mut self, _: &Observations) -> Action {
        Action::TurnLeft
    }
}

#[test]
fn stop_ends_the_episode_where_the_agent_stands() {
    let cfg = EnvConfig {
        sensors: SensorSet::NONE,
        ..EnvConfig::default()
    };
    let w = world(&cfg);
    let mut env = Env::new(Arc::clone(&w), cfg);
    let ep = episode(&w, 1);
    let obs = env.reset(&ep).unwrap();
    assert_eq!(obs.instruction_tokens.as_ref(), &[5, 6, 7]);
    let r = env.step(Action::Stop).unwrap();
    assert!(r.done);
    assert_eq!(r.observations.pose.position, ep.start.position);
    assert_eq!(r.observations.steps_taken, 1);
    assert!(matches!(
        env.step(Action::MoveForward),
        Err(EnvError::EpisodeOver)
    ));
}

#[test]
fn the_action_cap_ends_an_episode_without_stop() {
    let cfg = EnvConfig {
        max_steps: 37,
        ..EnvConfig::default()
    };
    let w = world(&cfg);
    let mut env = Env::new(Arc::clone(&w), cfg);
    let rec = rollout(&mut env, &mut Spinner, &episode(&w, 2)).unwrap();
    assert_eq!(rec.actions.len(), 37);
    assert!(!rec.stopped);
    assert_eq!(rec.poses.len(), 38);
    assert_eq!(rec.expert_actions.len(), 37);
    // Turning never moves the agent.
    assert!(rec
        .poses
        .iter()
        .all(|p| p.position == rec.poses[0].position));
}

#[test]
fn observations_have_the_configured_sizes() {
    let cfg = EnvConfig {
        rgb_size_px: 12,
        depth_size_px: 16,
        ..EnvConfig::default()
    };
    let w = world(&cfg);
    let mut env = Env::new(Arc::clone(&w), cfg);
    let obs = env.reset(&episode(&w, 3)).unwrap();
    assert_eq!(obs.rgb.len(), 12 * 12 * 3);
    assert_eq!(obs.depth.len(), 16 * 16);
    assert_eq!(obs.semantic.len(), 16 * 16);
    assert_eq!(obs.instance.len(), 16 * 16);
    assert!(obs.depth.iter().all(|d| (0.0..=1.0).contains(d)));
    assert!(obs.semantic.iter().any(|c| *c != 0));
}

#[test]
fn a_start_off_the_navigable_space_is_refused() {
    let cfg = EnvConfig::default();
    let w = world(&cfg);
    let mut env = Env::new(Arc::clone(&w), cfg);
    let mut ep = episode(&w, 4);
    ep.start.position = Vec3::new(-500.0, 0.0, -500.0);
    assert!(matches!(
        env.reset(&ep),
        Err(EnvError::StartNotNavigable { .. })
    ));
    assert!(matches!(env.step(Action::Stop), Err(EnvError::NotReset)));
}

#[test]
fn same_episode_same_record() {
    let cfg = EnvConfig::default();
    let w = world(&cfg);
    let ep = episode(&w, 5);
    let run = || {
        let mut env = Env::new(Arc::clone(&w), cfg.clone());
        rollout(&mut env, &mut sasra_env::ExpertPolicy, &ep).unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn the_episode_height_is_kept_as_given_and_the_camera_rides_above_it() {
    // R2R-CE's y is the navmesh surface, about 7 cm above the scanned floor.
    let cfg = EnvConfig {
        rgb_size_px: 16,
        depth_size_px: 16,
        ..EnvConfig::default()
    };
    let w = world(&cfg);
    let on_floor = episode(&w, 3);
    let raised = EpisodeSpec {
        start: Pose {
            position: on_floor.start.position + Vec3::Y * 0.07,
            ..on_floor.start
        },
        ..on_floor.clone()
    };
    let mut env = Env::new(Arc::clone(&w), cfg.clone());
    let mut low = Env::new(Arc::clone(&w), cfg);
    env.reset(&raised).unwrap();
    low.reset(&on_floor).unwrap();
    for a in [Action::MoveForward, Action::TurnLeft, Action::MoveForward] {
        let high = env.step(a).unwrap().observations;
        let base = low.step(a).unwrap().observations;
        assert_eq!(high.pose.position.y, raised.start.position.y);
        assert_eq!(high.pose.position.x, base.pose.position.x);
        assert_eq!(high.pose.position.z, base.pose.position.z);
        // The camera is 7 cm higher, so the floor ahead is farther in the depth image.
        assert_ne!(high.depth, base.depth);
    }
}
