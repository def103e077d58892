//! The quick start: a house, an expert walk to a goal and the pictures of what it saw; the tiny
//! benchmark, a small SASRA trained on it by the protocol, its evaluation beside the blind
//! agents and the oracle, and one of its episodes drawn step by step.

use crate::args::{DemoArgs, ShowArgs};
use crate::picture::{class_image, depth_image, Image, TopDown};
use anyhow::{bail, Context, Result};
use glam::Vec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use sasra_agent::LearnedAgent;
use sasra_env::{rollout, EnvConfig, EpisodeSpec, ExpertPolicy, World};
use sasra_episodes::{generate_benchmark, Preset};
use sasra_eval::AgentKind;
use sasra_map::MapConfig;
use sasra_metrics::Aggregate;
use sasra_model::{ModelConfig, ModelKind, Preset as ModelPreset};
use sasra_protocol::{ProtocolConfig, Regime, RunOptions};
use sasra_render::{write_rgb_png, CameraSpec, Outputs};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{Pose, Rng, Scene};
use std::path::Path;
use std::sync::Arc;

/// Start-goal geodesic distances the demo accepts (m), as R2R-CE's paths run.
const DISTANCE_RANGE_M: (f32, f32) = (5.0, 20.0);
const TRIES: usize = 500;

/// What a demo writes in its `--out`, and the marker that says a directory holds one.
const MADE: [&str; 7] = [
    "house", "frames", "map.png", "bench", "eval", "train", "show",
];
const MARKER: &str = "demo.json";

pub fn run(a: &DemoArgs) -> Result<()> {
    if a.size == 0 || a.size > 2048 {
        bail!("--size {}: expected 1 to 2048 pixels", a.size);
    }
    replace_earlier_demo(&a.out)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let marker = serde_json::json!({ "seed": a.seed, "size": a.size });
    std::fs::write(a.out.join(MARKER), format!("{marker}\n"))
        .with_context(|| format!("cannot write {}", a.out.join(MARKER).display()))?;
    let house_dir = a.out.join("house");
    let house = generate(a.seed, &GenConfig::default());
    sasra_scene::save_house(&house, &house_dir)?;
    let cfg = EnvConfig {
        rgb_size_px: a.size,
        depth_size_px: a.size,
        ..EnvConfig::default()
    };
    let world = Arc::new(
        World::build(Scene::from_house(house, &house_dir), &cfg)
            .context("cannot build the navigable space of the generated house")?,
    );
    let episode = sample_episode(&world, a.seed)?;
    let mut env = sasra_env::Env::new(Arc::clone(&world), cfg.clone());
    let record = rollout(&mut env, &mut ExpertPolicy, &episode)?;
    let frames_dir = a.out.join("frames");
    std::fs::create_dir_all(&frames_dir)
        .with_context(|| format!("cannot create {}", frames_dir.display()))?;
    write_frames(&world, &record.poses, a.size, cfg.max_depth_m, &frames_dir)?;
    let map_path = a.out.join("map.png");
    write_map(&world, &record.poses, &episode, &map_path)?;

    let end = record
        .distance_to_goal_m
        .last()
        .copied()
        .unwrap_or(f32::INFINITY);
    say!(
        "house {} ({} rooms, {} triangles): expert walked {:.2} m geodesic in {} actions, \
         stopped {:.2} m from the goal",
        a.seed,
        world.scene.house.as_ref().map_or(0, |h| h.rooms.len()),
        world.scene.mesh.len(),
        record.distance_to_goal_m[0],
        record.actions.len(),
        end
    );
    say!("house:  {}", house_dir.display());
    say!(
        "frames: {}/NNN.png  (RGB | depth | semantic, one per step)",
        frames_dir.display()
    );
    say!(
        "map:    {}  (blue start, red goal, green path)",
        map_path.display()
    );
    benchmark(a)
}

/// Removes what an earlier demo wrote in `out` (a rerun, with another seed say, replaces it);
/// refuses a directory that holds one of those names without the demo's marker, which is not
/// ours to delete.
fn replace_earlier_demo(out: &Path) -> Result<()> {
    let present: Vec<&str> = MADE
        .iter()
        .copied()
        .filter(|n| out.join(n).exists())
        .collect();
    if present.is_empty() {
        return Ok(());
    }
    if !out.join(MARKER).is_file() {
        bail!(
            "{}: holds {} but no {MARKER}, so it is not a demo's directory; \
             give --out a new or a demo's directory",
            out.display(),
            present.join(", ")
        );
    }
    for name in present {
        let path = out.join(name);
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.with_context(|| format!("cannot remove the earlier {}", path.display()))?;
    }
    Ok(())
}

/// The tiny benchmark, and the three non-learning agents on its val_unseen split.
fn benchmark(a: &DemoArgs) -> Result<()> {
    let bench = a.out.join("bench");
    let progress = super::progress::Progress::new("houses");
    generate_benchmark(&Preset::Tiny.config(), a.seed, &bench, &|_, done, total| {
        progress.update(done, total)
    })?;
    progress.finish();
    let split = bench.join("val_unseen").join("val_unseen.json.gz");
    let scenes = bench.join("scenes");
    let mut rows = Vec::new();
    for agent in [AgentKind::Random, AgentKind::Forward, AgentKind::Oracle] {
        let out = a.out.join("eval").join(agent.name());
        let stats = super::eval::run_agent(
            std::sync::Arc::new(agent),
            sasra_env::EnvConfig::default(),
            &split,
            &scenes,
            &out,
            a.seed,
            false,
        )?;
        rows.push((agent.name(), stats));
    }
    if a.epochs > 0 {
        let stats = sasra(a, &bench, &split, &scenes)?;
        rows.insert(2, ("sasra", stats));
    }
    let table: Vec<(&str, &Aggregate)> = rows.iter().map(|(n, s)| (*n, s)).collect();
    say!(
        "\nthe tiny benchmark's val_unseen ({}), seed {}:",
        split.display(),
        a.seed
    );
    say!("{}", super::eval::table(&table));
    say!(
        "results: {}/<agent>/{{stats.json, episodes.jsonl, predictions.json}}",
        a.out.join("eval").display()
    );
    Ok(())
}

/// A small SASRA trained by the protocol on the tiny benchmark (teacher forcing for
/// `--epochs`, then one DAgger round), evaluated on val_unseen, and one of its episodes drawn
/// as the paper's Figure 4 draws one (its first success, else its first episode).
fn sasra(a: &DemoArgs, bench: &Path, split: &Path, scenes: &Path) -> Result<Aggregate> {
    let run = a.out.join("train").join("sasra");
    let opts = RunOptions {
        bench_dir: bench.to_path_buf(),
        out_dir: run.clone(),
        model: ModelConfig::preset(ModelKind::Sasra, None, ModelPreset::Tiny)?,
        map: MapConfig::default(),
        env: EnvConfig::default(),
        protocol: ProtocolConfig {
            regime: Regime::TfDagger,
            batch_size: 4,
            max_epochs: a.epochs,
            patience: a.epochs,
            min_lr: 1e-4,
            max_lr: 3e-3,
            lr_cycle_epochs: 2.0,
            // The tiny run's LR peaks at 3e-3: clipping (1 per parameter) keeps it stable.
            grad_clip_norm: Some(1.0),
            dagger_rounds: 1,
            dagger_epochs: 1,
            dagger_episodes: Some(12),
            ..ProtocolConfig::default()
        },
        seed: a.seed,
        word_embeddings: None,
        start_checkpoint: None,
        backbones: None,
        shards: None,
        store_from: None,
        save_every: None,
    };
    eprintln!(
        "training a small SASRA on the tiny benchmark's train split ({})",
        run.display()
    );
    super::train::run_protocol(&opts)?;
    let checkpoint = run.join("best").join("checkpoint.safetensors");
    let learned = LearnedAgent::load(&checkpoint, &EnvConfig::default())
        .with_context(|| format!("cannot load {}", checkpoint.display()))?;
    let learned = Arc::new(learned);
    let eval_dir = a.out.join("eval").join("sasra");
    let env = learned.env_config().clone();
    let opts = super::eval::options(learned.clone(), env, split, scenes, &eval_dir, a.seed);
    let stats = super::eval::run_batched(&opts, learned, super::eval::DEFAULT_BATCH)?;
    let episodes = sasra_eval::read_episodes(&eval_dir.join(sasra_eval::EPISODES_FILE))?;
    let first_success = episodes
        .iter()
        .filter(|e| e.metrics.success == 1.0)
        .map(|e| e.episode_id)
        .min();
    let first = episodes.iter().map(|e| e.episode_id).min();
    if let Some(episode) = first_success.or(first) {
        super::show::run(&ShowArgs {
            checkpoint,
            split: split.to_path_buf(),
            scenes: scenes.to_path_buf(),
            episode,
            out: a.out.join("show"),
            overview: 6,
            max_steps: None,
        })?;
    }
    Ok(stats)
}

/// A start and goal on the main island, `DISTANCE_RANGE_M` apart by geodesic distance.
fn sample_episode(world: &World, seed: u64) -> Result<EpisodeSpec> {
    let mut rng = Rng::derive(seed, 0xde70);
    let (lo, hi) = DISTANCE_RANGE_M;
    let mut best: Option<(f32, Vec3, Vec3)> = None;
    for _ in 0..TRIES {
        let start = world.grid.sample_navigable(&mut rng);
        let goal = world.grid.sample_navigable(&mut rng);
        let d = world.geodesic.geodesic_distance(start, goal);
        if !d.is_finite() {
            continue;
        }
        if (lo..=hi).contains(&d) {
            best = Some((d, start, goal));
            break;
        }
        if best.is_none_or(|(bd, _, _)| d > bd) {
            best = Some((d, start, goal));
        }
    }
    let (_, start, goal) = best.context("the house has no two connected navigable points")?;
    let yaw = rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI);
    Ok(EpisodeSpec {
        episode_id: 0,
        scene_id: "house".into(),
        start: Pose::from_yaw(start, yaw),
        goal,
        instruction_tokens: Vec::new(),
        instruction_text: String::new(),
    })
}

fn write_frames(
    world: &World,
    poses: &[Pose],
    size: u32,
    max_depth_m: f32,
    dir: &Path,
) -> Result<()> {
    let spec = CameraSpec {
        max_depth_m,
        ..CameraSpec::square(size)
    };
    let bar = ProgressBar::new(poses.len() as u64).with_style(
        ProgressStyle::with_template("rendering {bar:30} {pos}/{len} frames")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    poses.par_iter().enumerate().try_for_each(|(i, pose)| {
        let f = world.renderer.render(pose, &spec, Outputs::ALL);
        let rgb = Image {
            width: f.width,
            height: f.height,
            rgb: f.rgb.clone(),
        };
        let strip = Image::hstack(
            &[
                rgb,
                depth_image(f.width, f.height, &f.depth_m, max_depth_m),
                class_image(f.width, f.height, &f.class),
            ],
            4,
        );
        let path = dir.join(format!("{i:03}.png"));
        bar.inc(1);
        write_rgb_png(&path, strip.width, strip.height, &strip.rgb)
    })?;
    bar.finish_and_clear();
    Ok(())
}

fn write_map(world: &World, poses: &[Pose], ep: &EpisodeSpec, path: &Path) -> Result<()> {
    let mut map = TopDown::new(&world.renderer, &world.grid, 40);
    if let Some(route) = world.geodesic.shortest_path(ep.start.position, ep.goal) {
        map.path(&route, 2.0, [250, 200, 60]);
    }
    let walked: Vec<Vec3> = poses.iter().map(|p| p.position).collect();
    map.path(&walked, 3.0, [30, 160, 60]);
    map.marker(ep.start.position, 6.0, [40, 80, 230]);
    map.marker(ep.goal, 6.0, [220, 40, 40]);
    write_rgb_png(path, map.image.width, map.image.height, &map.image.rgb)?;
    Ok(())
}
