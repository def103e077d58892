use crate::args::{BenchArgs, BenchTarget};
use anyhow::{bail, Context, Result};
use sasra_env::{EnvConfig, World};
use sasra_render::{CameraSpec, Outputs};
use sasra_scene::{Pose, Rng};
use serde_json::json;

/// Poses the render benchmark cycles through: random navigable points, random headings.
const BENCH_POSES: usize = 64;

pub fn run(a: &BenchArgs) -> Result<()> {
    if !(a.seconds.is_finite() && a.seconds >= 0.0) {
        bail!("--seconds {}: expected a non-negative number", a.seconds);
    }
    let pool = super::thread_pool(a.threads)?;
    let scene = super::load_scene(&a.scene)?;
    let source = scene.source.clone();
    let world = World::build(scene, &EnvConfig::default())
        .with_context(|| format!("cannot build the navigable space of {}", source.display()))?;
    let mut rng = Rng::new(a.seed);
    let line = pool.install(|| match a.target {
        BenchTarget::Render => render(a, &world, &mut rng),
        BenchTarget::Nav => {
            let r = sasra_nav::bench_nav(&world.grid, &mut rng, a.seconds);
            json!({ "bench": "nav", "queries_per_s": r.queries_per_s, "field_build_ms": r.field_build_ms,
                    "grid_nx": r.grid_nx, "grid_nz": r.grid_nz, "navigable_cells": r.navigable_cells,
                    "cell_size_m": f64::from(r.cell_size_m * 1000.0).round() / 1000.0, "threads": 1 })
        }
        BenchTarget::Expert => {
            let r = sasra_nav::bench_expert(&world.grid, &mut rng, a.seconds);
            json!({ "bench": "expert", "actions_per_s": r.actions_per_s, "field_build_ms": r.field_build_ms,
                    "episodes": r.episodes, "actions": r.actions, "episodes_reached": r.episodes_reached,
                    "threads": 1 })
        }
    });
    say!("{line}");
    Ok(())
}

fn render(a: &BenchArgs, world: &World, rng: &mut Rng) -> serde_json::Value {
    let poses: Vec<Pose> = (0..BENCH_POSES)
        .map(|_| {
            let p = world.grid.sample_navigable(rng);
            Pose::from_yaw(
                p,
                rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI),
            )
        })
        .collect();
    let outputs = if a.depth_only {
        Outputs::DEPTH
    } else {
        Outputs::ALL
    };
    let spec = CameraSpec::square(a.size);
    let r = sasra_render::bench(&world.renderer, &poses, &spec, outputs, a.seconds);
    json!({
        "bench": "render",
        "outputs": if a.depth_only { "depth" } else { "rgb+depth+semantic" },
        "frames_per_s": r.frames_per_s,
        "best_frames_per_s": r.best_frames_per_s,
        "rays_per_s": r.rays_per_s,
        "width": r.width,
        "height": r.height,
        "threads": r.threads,
        "triangles": world.scene.mesh.len(),
        "frames": r.frames,
    })
}
