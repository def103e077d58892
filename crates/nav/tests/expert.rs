//! The expert, hard: hundreds of random (start pose, goal) pairs on a dozen hand-built houses
//! of several layouts. Every run must stop inside the goal radius, without excess steps, loops
//! or left-right thrashing.

use rayon::prelude::*;
use sasra_nav::{
    expert_trajectory, testhouse, Action, ExpertConfig, NavConfig, NavGrid, TrajectoryEnd,
};
use sasra_scene::{House, Pose, Rng};
use std::collections::BTreeMap;
use std::f32::consts::PI;

/// One run's figures.
#[derive(Debug)]
struct Run {
    geodesic_m: f32,
    actions: usize,
    forwards: usize,
    reached: bool,
    collisions: usize,
    longest_alternation: usize,
    most_state_visits: usize,
}

/// The longest stretch of consecutive turns alternating left and right.
fn longest_alternation(actions: &[Action]) -> usize {
    let (mut best, mut run) = (0, 0);
    for (k, a) in actions.iter().enumerate() {
        let turn = matches!(a, Action::TurnLeft | Action::TurnRight);
        run = match (turn, k.checked_sub(1).map(|p| actions[p])) {
            (false, _) => 0,
            (true, Some(prev)) if run > 0 && prev != *a => run + 1,
            (true, _) => 1,
        };
        best = best.max(run);
    }
    best
}

/// How often the most visited (cell, heading) state was visited.
fn most_state_visits(grid: &NavGrid, poses: &[Pose]) -> usize {
    let mut seen: BTreeMap<(usize, i32), usize> = BTreeMap::new();
    for p in poses {
        let (x, z) = (p.position.x, p.position.z);
        let g = grid.geom();
        let cell = g.cell_of(x, z).map_or(usize::MAX, |(i, j)| j * g.nx + i);
        let heading = ((p.yaw_rad().to_degrees() / 15.0).round() as i32).rem_euclid(24);
        *seen.entry((cell, heading)).or_default() += 1;
    }
    seen.values().copied().max().unwrap_or(0)
}

fn houses() -> Vec<House> {
    let mut v = vec![
        testhouse::five_rooms(),
        testhouse::corridor_house(),
        testhouse::wall_room(),
        testhouse::open_room(5.0, 4.0),
    ];
    v.extend((1..=12).map(testhouse::random_house));
    v
}

/// `goals` goals and `starts` start poses per goal on house `k`, its grid built from the
/// solids or (`from_mesh`) from the mesh.
fn runs_on(k: usize, house: &House, from_mesh: bool, goals: usize, starts: usize) -> Vec<Run> {
    let cfg = NavConfig::default();
    let grid = match from_mesh {
        true => NavGrid::from_mesh(&house.mesh(), &cfg).unwrap(),
        false => NavGrid::from_house(house, &cfg).unwrap(),
    };
    let cfg = ExpertConfig::default();
    let mut rng = Rng::derive(2024, k as u64);
    let mut out = Vec::new();
    for _ in 0..goals {
        let field = grid.distance_field(grid.sample_navigable(&mut rng));
        for _ in 0..starts {
            let start = Pose::from_yaw(grid.sample_navigable(&mut rng), rng.range_f32(-PI, PI));
            let geodesic_m = field.distance(start.position);
            let t = expert_trajectory(&grid, &field, start, &cfg, 500).unwrap();
            let end = t.poses.last().unwrap().position;
            out.push(Run {
                geodesic_m,
                actions: t.actions.len(),
                forwards: t
                    .actions
                    .iter()
                    .filter(|a| **a == Action::MoveForward)
                    .count(),
                reached: t.end == TrajectoryEnd::Stopped && field.distance(end) < cfg.goal_radius_m,
                collisions: t.collisions,
                longest_alternation: longest_alternation(&t.actions),
                most_state_visits: most_state_visits(&grid, &t.poses),
            });
        }
    }
    out
}

#[test]
fn the_expert_reaches_every_goal_without_loops_or_thrashing() {
    let houses = houses();
    // Every house from its solids, the first four from their meshes too.
    let jobs: Vec<(usize, bool)> = (0..houses.len())
        .map(|k| (k, false))
        .chain((0..4).map(|k| (k, true)))
        .collect();
    let runs: Vec<Run> = jobs
        .par_iter()
        .flat_map_iter(|&(k, mesh)| runs_on(k + 100 * usize::from(mesh), &houses[k], mesh, 6, 5))
        .collect();
    let reached = runs.iter().filter(|r| r.reached).count();
    let far: Vec<&Run> = runs.iter().filter(|r| r.geodesic_m > 1.0).collect();
    let mean = |f: &dyn Fn(&Run) -> usize| {
        far.iter()
            .map(|r| f(r) as f32 / (r.geodesic_m / 0.25))
            .sum::<f32>()
            / far.len() as f32
    };
    let (ratio, forward_ratio) = (mean(&|r| r.actions), mean(&|r| r.forwards));
    let worst_alternation = runs
        .iter()
        .map(|r| r.longest_alternation)
        .max()
        .unwrap_or(0);
    let worst_visits = runs.iter().map(|r| r.most_state_visits).max().unwrap_or(0);
    let collisions: usize = runs.iter().map(|r| r.collisions).sum();
    eprintln!(
        "{} runs on {} grids: {reached} reached; over the {} runs longer than 1 m, mean \
         actions / (geodesic / 0.25) = {ratio:.3} and forwards / (geodesic / 0.25) = \
         {forward_ratio:.3}; longest L/R alternation {worst_alternation}; most visits of one \
         (cell, heading) {worst_visits}; {collisions} collisions",
        runs.len(),
        jobs.len(),
        far.len()
    );
    for r in &runs {
        assert!(r.reached, "{r:?}");
        // Forward steps for the geodesic, three times over, plus a half turn at the start.
        let allowance = 3.0 * r.geodesic_m / 0.25 + 13.0;
        assert!((r.actions as f32) <= allowance, "{r:?}");
        assert!(r.longest_alternation <= 4, "{r:?}");
        assert!(r.most_state_visits <= 2, "{r:?}");
    }
    assert!(runs.len() >= 500);
    // Forward steps follow the geodesic closely; the rest are turns (VLN-CE's R2R paths
    // average about 1.5 actions per geodesic step, with longer paths and fewer initial turns).
    assert!(forward_ratio < 1.1, "{forward_ratio}");
    assert!(ratio < 1.8, "{ratio}");
}
