//! `sasra show`: one episode of a trained agent, step by step, as the paper's Figure 4 shows
//! one: at each step the RGB, depth and semantic images the agent saw, its egocentric semantic
//! map and the action it took, above a top-down map of the house with its path so far (blue),
//! the reference path (green) and the goal (red). One PNG per step, an animated GIF of the
//! whole episode, an overview of a few steps, and the episode's actions and metrics as JSON.

use crate::args::ShowArgs;
use crate::picture::{class_image, depth_image, Image, TopDown};
use anyhow::{bail, Context, Result};
use glam::Vec3;
use sasra_agent::LearnedAgent;
use sasra_data::{ground_truth_path, read_dataset, read_ground_truth};
use sasra_env::{Action, Env, EnvConfig, EpisodeRecord, Observations, Policy, SensorSet};
use sasra_metrics::MetricsConfig;
use sasra_render::write_rgb_png;
use std::path::Path;
use std::sync::Arc;

/// Pixels between the panels of a frame.
const GAP: u32 = 4;
const BACKGROUND: [u8; 3] = [24, 24, 24];
const AGENT: [u8; 3] = [40, 110, 255];
const REFERENCE: [u8; 3] = [30, 190, 70];
const GOAL: [u8; 3] = [235, 40, 40];
const ICON: [u8; 3] = [255, 255, 255];
/// The GIF's frame time, hundredths of a second.
const GIF_DELAY: u16 = 25;

pub fn run(a: &ShowArgs) -> Result<()> {
    if !(1..=12).contains(&a.overview) {
        bail!("--overview {}: expected 1 to 12 steps", a.overview);
    }
    let agent = LearnedAgent::load(&a.checkpoint, &EnvConfig::default())
        .with_context(|| format!("cannot load the checkpoint {}", a.checkpoint.display()))?;
    let env_cfg = agent.env_config().clone();
    let split_file = super::eval::split_file(&a.split)?;
    let dataset = read_dataset(&split_file)?;
    let Some(episode) = dataset.episodes.iter().find(|e| e.episode_id == a.episode) else {
        let first: Vec<String> = dataset
            .episodes
            .iter()
            .take(5)
            .map(|e| e.episode_id.to_string())
            .collect();
        bail!(
            "{}: no episode {} (it holds {} episodes; the first ids are {})",
            split_file.display(),
            a.episode,
            dataset.episodes.len(),
            first.join(", ")
        );
    };
    let gt_file = ground_truth_path(&split_file);
    let ground_truth = read_ground_truth(&gt_file)?;
    let Some(gt) = ground_truth.get(&a.episode) else {
        bail!(
            "{}: no ground truth for episode {}",
            gt_file.display(),
            a.episode
        );
    };
    let spec = sasra_eval::episode_spec(episode)?;
    let worlds = sasra_eval::load_worlds(&[&spec], &a.scenes, &env_cfg)?;
    let Some(world) = worlds.get(&spec.scene_id) else {
        bail!("scene {} was not loaded", spec.scene_id);
    };
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;

    let mut env = Env::new(Arc::clone(world), env_cfg.clone());
    env.set_sensors(SensorSet::ALL);
    let mut policy = agent.policy()?;
    policy.reset(&spec);
    let size = env_cfg.rgb_size_px.max(env_cfg.depth_size_px);
    let strip_width = 4 * size + 3 * GAP;
    let geom = world.grid.geom();
    let width_m = (geom.nx as f32 * geom.cell_size_m).max(1.0);
    let px_per_m = ((strip_width as f32 / width_m).floor() as u32).clamp(4, 100);
    let house = TopDown::new(&world.renderer, &world.grid, px_per_m);
    let reference: Vec<Vec3> = gt
        .locations
        .iter()
        .map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();

    let mut obs = env.reset(&spec)?;
    let mut record = EpisodeRecord::begin(&env, &obs);
    let mut frames = Vec::new();
    loop {
        let action = policy
            .try_act(&obs)
            .with_context(|| format!("step {} of episode {}", frames.len(), a.episode))?;
        let crop = policy.observer().map().map(|m| m.egocentric_rgb(&obs.pose));
        let path: Vec<Vec3> = record.poses.iter().map(|p| p.position).collect();
        let view = View {
            obs: &obs,
            crop,
            max_depth_m: env_cfg.max_depth_m,
            size,
        };
        let frame = view.frame(&house, &path, &reference, spec.goal, action);
        let file = a.out.join(format!("step_{:03}.png", frames.len()));
        write_rgb_png(&file, frame.width, frame.height, &frame.rgb)?;
        frames.push(frame);
        let (done, _) = record.step(&mut env, &mut obs, action)?;
        if done || a.max_steps.is_some_and(|m| record.actions.len() >= m) {
            break;
        }
    }
    let cut = !record.stopped && a.max_steps == Some(record.actions.len());

    let metrics = sasra_eval::record_metrics(&record, gt, &MetricsConfig::default())?;
    let overview = overview(&frames, a.overview);
    write_rgb_png(
        &a.out.join("overview.png"),
        overview.width,
        overview.height,
        &overview.rgb,
    )?;
    write_gif(&a.out.join("episode.gif"), &frames)?;
    let steps: Vec<serde_json::Value> = record
        .actions
        .iter()
        .enumerate()
        .map(|(i, action)| {
            let p = record.poses[i].position;
            serde_json::json!({
                "step": i,
                "action": action.name(),
                "expert_action": record.expert_actions[i].name(),
                "position": [p.x, p.y, p.z],
                "distance_to_goal": record.distance_to_goal_m[i],
            })
        })
        .collect();
    let summary = serde_json::json!({
        "episode_id": a.episode,
        "scene_id": spec.scene_id,
        "instruction": spec.instruction_text,
        "checkpoint": a.checkpoint,
        "metrics": metrics,
        "cut_at_max_steps": cut,
        "steps": steps,
    });
    let json_file = a.out.join("episode.json");
    std::fs::write(&json_file, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("cannot write {}", json_file.display()))?;
    say!("episode {}: {}", a.episode, spec.instruction_text);
    say!(
        "{} actions, {}: SR {}, SPL {:.3}, nDTW {:.3}, NE {:.2} m",
        record.actions.len(),
        if record.stopped {
            "stopped"
        } else if cut {
            "cut at --max-steps (metrics of the part shown)"
        } else {
            "ran out of actions"
        },
        metrics.success,
        metrics.spl,
        metrics.ndtw,
        metrics.distance_to_goal
    );
    say!(
        "wrote {}/step_NNN.png ({} steps), episode.gif, overview.png, episode.json",
        a.out.display(),
        frames.len()
    );
    Ok(())
}

/// What the agent had at one step.
struct View<'a> {
    obs: &'a Observations,
    /// The egocentric map crop `(width, height, RGB8)`, for models with a map.
    crop: Option<(u32, u32, Vec<u8>)>,
    max_depth_m: f32,
    /// The side of each panel of the strip, pixels.
    size: u32,
}

impl View<'_> {
    /// RGB | depth | semantic | map crop above the house with the paths and the action.
    fn frame(
        &self,
        house: &TopDown,
        path: &[Vec3],
        reference: &[Vec3],
        goal: Vec3,
        action: Action,
    ) -> Image {
        let o = self.obs;
        let rgb = Image::from_rgb8(o.rgb_size_px, o.rgb_size_px, &o.rgb);
        let depth_m: Vec<f32> = o.depth.iter().map(|d| d * self.max_depth_m).collect();
        let d = o.depth_size_px;
        let crop = match &self.crop {
            Some((w, h, px)) => Image::from_rgb8(*w, *h, px),
            None => Image::new(1, 1, BACKGROUND),
        };
        let panels = [
            rgb,
            depth_image(d, d, &depth_m, self.max_depth_m),
            class_image(d, d, &o.semantic),
            crop,
        ]
        .map(|p| p.resized(self.size, self.size));
        let mut strip = Image::hstack(&panels, GAP);
        // The agent in its map crop: the centre, facing up.
        let centre = 3.0 * (self.size + GAP) as f32 + self.size as f32 / 2.0;
        strip.disc(centre, self.size as f32 / 2.0, 2.5, AGENT);
        let mut map = house.clone();
        map.path(reference, 2.0, REFERENCE);
        map.path(path, 2.0, AGENT);
        map.marker(goal, 4.0, GOAL);
        if let Some(&here) = path.last() {
            map.marker(here, 3.5, AGENT);
            let ahead = map.to_px(here + o.pose.forward() * 0.6);
            map.image.line(map.to_px(here), ahead, 2.0, AGENT);
        }
        draw_action(&mut map.image, action);
        Image::vstack(&[strip, map.image], GAP, BACKGROUND)
    }
}

/// The action as a white glyph in the top-left corner: an arrow up (forward), left or right
/// (turns), a square (STOP).
fn draw_action(img: &mut Image, action: Action) {
    let (x, y, r) = (14.0, 14.0, 9.0);
    img.disc(x, y, r + 3.0, BACKGROUND);
    let line = |img: &mut Image, a: (f32, f32), b: (f32, f32)| img.line(a, b, 2.0, ICON);
    match action {
        Action::MoveForward => {
            line(img, (x, y + r), (x, y - r));
            line(img, (x, y - r), (x - 5.0, y - r + 5.0));
            line(img, (x, y - r), (x + 5.0, y - r + 5.0));
        }
        Action::TurnLeft | Action::TurnRight => {
            let s = if action == Action::TurnLeft {
                -1.0
            } else {
                1.0
            };
            line(img, (x - s * r, y), (x + s * r, y));
            line(img, (x + s * r, y), (x + s * (r - 5.0), y - 5.0));
            line(img, (x + s * r, y), (x + s * (r - 5.0), y + 5.0));
        }
        Action::Stop => {
            for k in 0..=12 {
                let t = k as f32 * 1.5 - r;
                line(img, (x - r, y + t), (x + r, y + t));
            }
        }
    }
}

/// `n` steps spread evenly from the first to the last, three to a row.
fn overview(frames: &[Image], n: usize) -> Image {
    let n = n.min(frames.len()).max(1);
    let picks: Vec<usize> = (0..n)
        .map(|k| {
            if n == 1 {
                0
            } else {
                k * (frames.len() - 1) / (n - 1)
            }
        })
        .collect();
    let rows: Vec<Image> = picks
        .chunks(3)
        .map(|row| {
            let imgs: Vec<Image> = row.iter().map(|&i| frames[i].clone()).collect();
            Image::hstack(&imgs, 3 * GAP)
        })
        .collect();
    Image::vstack(&rows, 3 * GAP, BACKGROUND)
}

/// The frames as an animated GIF that loops, each colour mapped to a fixed 6 x 7 x 6 colour
/// cube (deterministic, so the same episode gives the same file).
fn write_gif(path: &Path, frames: &[Image]) -> Result<()> {
    let (Some(w), Some(h)) = (
        frames.iter().map(|f| f.width).max(),
        frames.iter().map(|f| f.height).max(),
    ) else {
        bail!("no frames to write into {}", path.display());
    };
    let (w16, h16) = (
        u16::try_from(w).context("frame too wide for a GIF")?,
        u16::try_from(h).context("frame too tall for a GIF")?,
    );
    let levels = [6u32, 7, 6];
    let mut palette = Vec::with_capacity(256 * 3);
    for r in 0..levels[0] {
        for g in 0..levels[1] {
            for b in 0..levels[2] {
                for (v, n) in [(r, levels[0]), (g, levels[1]), (b, levels[2])] {
                    palette.push((v * 255 / (n - 1)) as u8);
                }
            }
        }
    }
    let index = |c: [u8; 3]| {
        let q = |v: u8, n: u32| (u32::from(v) * (n - 1) + 127) / 255;
        (q(c[0], levels[0]) * levels[1] * levels[2]
            + q(c[1], levels[1]) * levels[2]
            + q(c[2], levels[2])) as u8
    };
    let tmp = path.with_extension("gif.tmp");
    let file =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w16, h16, &palette)
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    encoder.set_repeat(gif::Repeat::Infinite)?;
    for f in frames {
        let full = if (f.width, f.height) == (w, h) {
            f.clone()
        } else {
            let mut canvas = Image::new(w, h, BACKGROUND);
            canvas.blit(f, 0, 0);
            canvas
        };
        let frame = gif::Frame {
            width: w16,
            height: h16,
            delay: GIF_DELAY,
            buffer: full.rgb.iter().map(|&c| index(c)).collect(),
            ..gif::Frame::default()
        };
        encoder
            .write_frame(&frame)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
    }
    let mut out = encoder
        .into_inner()
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    std::io::Write::flush(&mut out).with_context(|| format!("cannot write {}", tmp.display()))?;
    drop(out);
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
