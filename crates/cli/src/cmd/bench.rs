use crate::args::{BenchArgs, BenchTarget};
use anyhow::{bail, Context, Result};
use sasra_env::{EnvConfig, World};
use sasra_render::{CameraSpec, Outputs};
use sasra_scene::{Pose, Rng};
use serde_json::json;

/// The machine's CPU time that the hypervisor gave to others while a bench ran (the `steal`
/// column of `/proc/stat`, as `vmstat`'s `st`): on a shared virtual machine a figure measured
/// with much of it is not the code's speed. Linux only; elsewhere nothing is added.
struct Steal(Option<[u64; 2]>);

impl Steal {
    /// `[steal, total]` jiffies of all CPUs so far.
    fn read() -> Option<[u64; 2]> {
        let stat = std::fs::read_to_string("/proc/stat").ok()?;
        let fields: Vec<u64> = stat
            .lines()
            .next()?
            .strip_prefix("cpu ")?
            .split_whitespace()
            .take(8)
            .map(|f| f.parse().ok())
            .collect::<Option<_>>()?;
        (fields.len() == 8).then(|| [fields[7], fields.iter().sum()])
    }

    fn start() -> Self {
        Self(Self::read())
    }

    /// The bench's report as one JSON line, with `cpu_steal` (the fraction of all CPU time
    /// stolen since [`Steal::start`]) added where it can be known.
    fn annotate(&self, report: &impl serde::Serialize) -> Result<String> {
        let mut v = serde_json::to_value(report)?;
        if let (Some([s0, t0]), Some([s1, t1]), Some(map)) =
            (self.0, Self::read(), v.as_object_mut())
        {
            let fraction = (s1 - s0) as f64 / (t1 - t0).max(1) as f64;
            map.insert(
                "cpu_steal".into(),
                json!((fraction * 1000.0).round() / 1000.0),
            );
        }
        Ok(v.to_string())
    }
}

/// Poses the render benchmark cycles through: random navigable points, random headings.
const BENCH_POSES: usize = 64;

pub fn run(a: &BenchArgs) -> Result<()> {
    if !(a.seconds.is_finite() && a.seconds >= 0.0) {
        bail!("--seconds {}: expected a non-negative number", a.seconds);
    }
    let pool = super::thread_pool(a.threads)?;
    if a.target == BenchTarget::Train {
        if a.scene.is_some() {
            bail!("bench train takes no scene: it measures the model on seeded inputs");
        }
        let cfg = super::train::model_config(&a.model, None, a.preset)?;
        let steal = Steal::start();
        let r = pool.install(|| {
            let shards = a.shards.unwrap_or_else(sasra_model::train::default_shards);
            sasra_model::bench_train_kind(
                cfg.kind,
                super::train::model_preset(a.preset),
                shards,
                a.steps,
            )
        })?;
        say!("{}", steal.annotate(&r)?);
        return Ok(());
    }
    if a.target == BenchTarget::Encoders {
        if a.scene.is_some() {
            bail!("bench encoders takes no scene: it measures the backbones on seeded inputs");
        }
        let preset = super::train::model_preset(a.preset);
        let steal = Steal::start();
        let r = pool.install(|| sasra_model::bench_encoders(preset, 5))?;
        say!("{}", steal.annotate(&r)?);
        return Ok(());
    }
    let Some(scene) = &a.scene else {
        bail!(
            "bench {:?} needs a scene: a house directory, house.json or a mesh",
            a.target
        );
    };
    let scene = super::load_scene(scene, a.up)?;
    let source = scene.source.clone();
    let world = World::build(scene, &EnvConfig::default())
        .with_context(|| format!("cannot build the navigable space of {}", source.display()))?;
    let mut rng = Rng::new(a.seed);
    let line = pool.install(|| -> Result<serde_json::Value> { Ok(match a.target {
        BenchTarget::Render => render(a, &world, &mut rng),
        BenchTarget::Nav => {
            let r = sasra_nav::bench_nav(&world.grid, &mut rng, a.seconds);
            json!({ "bench": "nav", "queries_per_s": r.queries_per_s, "field_build_ms": r.field_build_ms,
                    "grid_nx": r.grid_nx, "grid_nz": r.grid_nz, "navigable_cells": r.navigable_cells,
                    "cell_size_m": f64::from(r.cell_size_m * 1000.0).round() / 1000.0, "threads": 1 })
        }
        BenchTarget::Map => map(a, &world, &mut rng)?,
        BenchTarget::Train | BenchTarget::Encoders => unreachable!("handled above"),
        BenchTarget::Expert => {
            let r = sasra_nav::bench_expert(&world.grid, &mut rng, a.seconds);
            json!({ "bench": "expert", "actions_per_s": r.actions_per_s, "field_build_ms": r.field_build_ms,
                    "episodes": r.episodes, "actions": r.actions, "episodes_reached": r.episodes_reached,
                    "threads": 1 })
        }
    })})?;
    say!("{line}");
    Ok(())
}

/// Random navigable points, random headings.
fn bench_poses(world: &World, rng: &mut Rng) -> Vec<Pose> {
    (0..BENCH_POSES)
        .map(|_| {
            let p = world.grid.sample_navigable(rng);
            Pose::from_yaw(
                p,
                rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI),
            )
        })
        .collect()
}

/// The semantic map on rendered frames: one thread, the per-agent cost of a step.
fn map(a: &BenchArgs, world: &World, rng: &mut Rng) -> Result<serde_json::Value> {
    let spec = CameraSpec::square(a.size);
    let frames: Vec<sasra_map::BenchFrame> = bench_poses(world, rng)
        .into_iter()
        .map(|pose| {
            let f = world.renderer.render(&pose, &spec, Outputs::ALL);
            sasra_map::BenchFrame {
                depth_m: f.depth_m,
                classes: f.class,
                pose,
            }
        })
        .collect();
    let cfg = sasra_map::MapConfig::default();
    let r = sasra_map::bench(
        &cfg,
        &frames,
        a.size,
        spec.hfov_deg,
        spec.max_depth_m,
        a.seconds,
    )?;
    Ok(json!({
        "bench": "map",
        "integrate_ms_per_frame": r.integrate_ms_per_frame,
        "crop_ms_per_frame": r.crop_ms_per_frame,
        "best_integrate_ms": r.best_integrate_ms,
        "best_crop_ms": r.best_crop_ms,
        "size": r.size_px,
        "frames": r.frames,
        "cell_m": cfg.cell_m,
        "tokens": cfg.tokens(),
        "threads": 1,
    }))
}

fn render(a: &BenchArgs, world: &World, rng: &mut Rng) -> serde_json::Value {
    let poses = bench_poses(world, rng);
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
