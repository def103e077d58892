//! The expert through the environment in generated houses: from random starts and headings to
//! random goals it must stop inside the goal radius, without wandering or thrashing.

use sasra_env::{rollout, Action, Env, EnvConfig, EpisodeSpec, ExpertPolicy, World};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{Pose, Rng, Scene};
use std::sync::Arc;

const HOUSES: u64 = 30;
const EPISODES_PER_HOUSE: u64 = 10;

/// The longest run of strictly alternating left/right turns.
fn longest_thrash(actions: &[Action]) -> usize {
    let (mut best, mut run) = (0, 0);
    for w in actions.windows(2) {
        let turns = matches!(w[0], Action::TurnLeft | Action::TurnRight)
            && matches!(w[1], Action::TurnLeft | Action::TurnRight)
            && w[0] != w[1];
        run = if turns { run + 1 } else { 0 };
        best = best.max(run);
    }
    best
}

#[test]
fn expert_reaches_and_stops_from_every_sampled_start() {
    let cfg = EnvConfig::default();
    let (mut episodes, mut actions, mut ideal) = (0usize, 0usize, 0.0f64);
    for seed in 0..HOUSES {
        let house = generate(seed, &GenConfig::default());
        let world = Arc::new(World::build(Scene::from_house(house, "mem"), &cfg).unwrap());
        let mut env = Env::new(Arc::clone(&world), cfg.clone());
        let mut rng = Rng::derive(seed, 77);
        for k in 0..EPISODES_PER_HOUSE {
            let start = world.grid.sample_navigable(&mut rng);
            let goal = world.grid.sample_navigable(&mut rng);
            let yaw = rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI);
            let spec = EpisodeSpec {
                episode_id: seed * 100 + k,
                scene_id: format!("house_{seed}"),
                start: Pose::from_yaw(start, yaw),
                goal,
                instruction_tokens: vec![],
                instruction_text: String::new(),
            };
            let rec = rollout(&mut env, &mut ExpertPolicy, &spec).unwrap();
            let d0 = rec.distance_to_goal_m[0];
            let end = *rec.distance_to_goal_m.last().unwrap();
            let what = format!("house {seed} episode {k}: start {start} goal {goal} d0 {d0:.2} m");
            assert!(
                rec.stopped,
                "{what}: never stopped in {} actions",
                rec.actions.len()
            );
            assert!(
                end < cfg.expert.goal_radius_m,
                "{what}: stopped {end:.2} m from the goal"
            );
            // Forward steps for the geodesic, plus turning on the spot at the start and at
            // corners: a wandering expert blows well past this.
            let bound = (d0 / 0.25 * 1.3) as usize + 40;
            assert!(
                rec.actions.len() <= bound,
                "{what}: {} actions > {bound}",
                rec.actions.len()
            );
            assert!(longest_thrash(&rec.actions) < 16, "{what}: thrashed");
            episodes += 1;
            actions += rec.actions.len();
            ideal += f64::from(d0 / 0.25);
        }
    }
    assert_eq!(episodes as u64, HOUSES * EPISODES_PER_HOUSE);
    eprintln!(
        "{episodes} episodes in {HOUSES} houses: {actions} expert actions, {:.0} forward steps \
         of geodesic distance ({:.2} actions per geodesic step)",
        ideal,
        actions as f64 / ideal
    );
    // On average the expert walks close to the geodesic: actions beyond the forward steps it
    // needs are turns and STOP.
    assert!(
        (actions as f64) < ideal * 1.6 + 12.0 * episodes as f64,
        "{actions} vs {ideal}"
    );
}
