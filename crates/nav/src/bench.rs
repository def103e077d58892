//! Throughput measurements the CLI's `bench` command reports: geodesic queries once a field
//! exists, field builds, and expert actions.

use crate::{apply, Action, ExpertConfig, GreedyFollower, NavGrid};
use sasra_scene::{Pose, Rng};
use std::f32::consts::PI;
use std::time::{Duration, Instant};

/// Distance-query and field-build throughput on one grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NavBenchReport {
    /// Distance-to-goal queries per second on a built field (single thread).
    pub queries_per_s: f64,
    /// Mean time to build one distance field (ms).
    pub field_build_ms: f64,
    /// Fields built to measure it.
    pub fields_built: usize,
    pub grid_nx: usize,
    pub grid_nz: usize,
    pub navigable_cells: usize,
    pub cell_size_m: f32,
}

/// Expert throughput on one grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ExpertBenchReport {
    /// Expert decisions (each followed by applying the action) per second, single thread,
    /// field builds excluded.
    pub actions_per_s: f64,
    /// Mean time to build the episodes' fields (ms), measured apart.
    pub field_build_ms: f64,
    pub episodes: usize,
    pub actions: usize,
    /// Episodes that ended with STOP inside the goal radius.
    pub episodes_reached: usize,
}

/// Builds fields to random goals for about a third of `min_seconds`, then times distance
/// queries at random navigable points for the rest.
pub fn bench_nav(grid: &NavGrid, rng: &mut Rng, min_seconds: f64) -> NavBenchReport {
    let budget = Duration::from_secs_f64(min_seconds.max(0.0));
    let (mut built, mut build_time) = (0usize, Duration::ZERO);
    let mut field = grid.distance_field(grid.sample_navigable(rng));
    while built == 0 || build_time < budget / 3 {
        let goal = grid.sample_navigable(rng);
        let t = Instant::now();
        field = grid.distance_field(goal);
        build_time += t.elapsed();
        built += 1;
    }
    let points: Vec<_> = (0..1 << 16).map(|_| grid.sample_navigable(rng)).collect();
    let (mut queries, mut sink, start) = (0u64, 0.0f32, Instant::now());
    while queries == 0 || start.elapsed() < budget * 2 / 3 {
        for p in &points {
            sink += field.distance(*p);
        }
        queries += points.len() as u64;
    }
    let elapsed = start.elapsed().as_secs_f64();
    std::hint::black_box(sink);
    NavBenchReport {
        queries_per_s: queries as f64 / elapsed,
        field_build_ms: build_time.as_secs_f64() * 1e3 / built as f64,
        fields_built: built,
        grid_nx: grid.geom().nx,
        grid_nz: grid.geom().nz,
        navigable_cells: grid.navigable_cell_count(),
        cell_size_m: grid.geom().cell_size_m,
    }
}

/// Runs the expert from random starts (random headings) to random goals, 500 actions at
/// most each, until `min_seconds` of expert time have passed.
pub fn bench_expert(grid: &NavGrid, rng: &mut Rng, min_seconds: f64) -> ExpertBenchReport {
    let budget = Duration::from_secs_f64(min_seconds.max(0.0));
    let cfg = ExpertConfig::default();
    let mut r = ExpertBenchReport {
        actions_per_s: 0.0,
        field_build_ms: 0.0,
        episodes: 0,
        actions: 0,
        episodes_reached: 0,
    };
    let (mut expert_time, mut build_time) = (Duration::ZERO, Duration::ZERO);
    while r.episodes == 0 || expert_time < budget {
        let goal = grid.sample_navigable(rng);
        let t = Instant::now();
        let field = grid.distance_field(goal);
        build_time += t.elapsed();
        let mut pose = Pose::from_yaw(grid.sample_navigable(rng), rng.range_f32(-PI, PI));
        let Ok(mut follower) = GreedyFollower::new(grid, &field, &cfg) else {
            break;
        };
        let t = Instant::now();
        for _ in 0..500 {
            r.actions += 1;
            let action = follower.next_action(&pose).unwrap_or(Action::Stop);
            if action == Action::Stop {
                r.episodes_reached +=
                    usize::from(field.distance(pose.position) < cfg.goal_radius_m);
                break;
            }
            pose = apply(grid, &pose, action, &cfg.motion).0;
        }
        expert_time += t.elapsed();
        r.episodes += 1;
    }
    r.actions_per_s = r.actions as f64 / expert_time.as_secs_f64().max(1e-9);
    r.field_build_ms = build_time.as_secs_f64() * 1e3 / r.episodes as f64;
    r
}
