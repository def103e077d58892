//! Frames at navigable poses of a benchmark's houses, and what the simulator knows about each:
//! the pretraining targets of [`sasra_model::pretrain`].

use glam::Vec3;
use rayon::prelude::*;
use sasra_env::{EnvConfig, World};
use sasra_model::pretrain::{FrameTargets, LAYOUT_SIDE, PATCH_CLASSES, RAYS};
use sasra_model::StepObs;
use sasra_render::Outputs;
use sasra_scene::{Pose, Rng};
use std::sync::Arc;

/// The square ahead of the agent that the layout target covers (m): `LAYOUT_M` wide, from the
/// agent to `LAYOUT_M` ahead.
pub const LAYOUT_M: f32 = 4.0;
/// The free-distance rays' headings from straight ahead (degrees, left positive) and reach.
pub const RAY_HEADINGS_DEG: [f32; RAYS] = [40.0, 20.0, 0.0, -20.0, -40.0];
pub const RAY_REACH_M: f32 = 5.0;
const RAY_STEP_M: f32 = 0.05;
/// A class is "in" a patch when it covers at least this share of the patch's pixels.
pub const PATCH_MIN_SHARE: f32 = 0.05;

/// One rendered frame with its targets.
#[derive(Clone, Debug)]
pub struct Frame {
    pub rgb: Vec<u8>,
    pub depth: Vec<f32>,
    pub targets: FrameTargets,
}

impl Frame {
    pub fn obs(&self) -> StepObs<'_> {
        StepObs {
            rgb: &self.rgb,
            depth: &self.depth,
            map: &[],
        }
    }
}

/// `n` frames over `worlds` (frame `i` in world `i % len`), each at a navigable point and
/// heading drawn from `(seed, label, i)`: the same frames whatever the thread count.
pub fn frames(
    worlds: &[Arc<World>],
    env: &EnvConfig,
    n: usize,
    seed: u64,
    label: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Frame> {
    let done = std::sync::atomic::AtomicUsize::new(0);
    (0..n)
        .into_par_iter()
        .map(|i| {
            let world = &worlds[i % worlds.len()];
            let mut rng = Rng::derive(seed, label.wrapping_add(i as u64));
            let position = world.grid.sample_navigable(&mut rng);
            let yaw = rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI);
            let frame = render(world, env, &Pose::from_yaw(position, yaw));
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                n,
            );
            frame
        })
        .collect()
}

/// What the agent's cameras see at `pose`, and the targets there.
pub fn render(world: &World, env: &EnvConfig, pose: &Pose) -> Frame {
    let rgb = world.render(pose, &env.rgb_camera(), Outputs::RGB);
    let outputs = Outputs {
        rgb: false,
        depth: true,
        semantic: true,
    };
    let d = world.render(pose, &env.depth_camera(), outputs);
    let targets = FrameTargets {
        patch: patch_classes(&d.class, d.width as usize),
        room: room_at(world, pose.position),
        layout: layout(world, pose),
        rays: rays(world, pose),
    };
    Frame {
        rgb: rgb.rgb.iter().flatten().copied().collect(),
        depth: d.depth_normalized(),
        targets,
    }
}

/// `[class][cell]` presence over the 7 x 7 grid of a square class image.
pub fn patch_classes(class: &[u8], side: usize) -> Vec<f32> {
    let grid = sasra_model::config::RGB_GRID;
    let mut counts = vec![0u32; PATCH_CLASSES * grid * grid];
    let mut pixels = vec![0u32; grid * grid];
    for (p, &c) in class.iter().enumerate() {
        let (row, col) = (p / side * grid / side, p % side * grid / side);
        let cell = row * grid + col;
        pixels[cell] += 1;
        if (c as usize) < PATCH_CLASSES {
            counts[c as usize * grid * grid + cell] += 1;
        }
    }
    counts
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let total = pixels[i % (grid * grid)].max(1) as f32;
            f32::from(k as f32 / total >= PATCH_MIN_SHARE)
        })
        .collect()
}

/// The type of the room whose floor holds `p` (`RoomType` in declaration order).
fn room_at(world: &World, p: Vec3) -> Option<usize> {
    let house = world.scene.house.as_ref()?;
    house
        .rooms
        .iter()
        .find(|r| r.rect.contains(p.x, p.z))
        .map(|r| r.room_type as usize)
}

/// The point `ahead` metres in front of the agent and `left` to its left.
fn offset(pose: &Pose, ahead: f32, left: f32) -> Vec3 {
    let f = pose.forward();
    let l = Vec3::new(f.z, 0.0, -f.x);
    pose.position + f * ahead + l * left
}

/// `[row][col]`: 1 where the centre of the cell is navigable; row 0 farthest ahead, col 0
/// leftmost.
fn layout(world: &World, pose: &Pose) -> Vec<f32> {
    let cell = LAYOUT_M / LAYOUT_SIDE as f32;
    let mut out = Vec::with_capacity(LAYOUT_SIDE * LAYOUT_SIDE);
    for row in 0..LAYOUT_SIDE {
        let ahead = LAYOUT_M - (row as f32 + 0.5) * cell;
        for col in 0..LAYOUT_SIDE {
            let left = LAYOUT_M / 2.0 - (col as f32 + 0.5) * cell;
            out.push(f32::from(
                world.grid.is_navigable(offset(pose, ahead, left)),
            ));
        }
    }
    out
}

/// Free distance along each heading (0..1 of the reach): how far the agent's floor position
/// could slide straight before leaving the navigable space.
fn rays(world: &World, pose: &Pose) -> Vec<f32> {
    RAY_HEADINGS_DEG
        .iter()
        .map(|deg| {
            let (s, c) = deg.to_radians().sin_cos();
            let mut d = 0.0;
            while d < RAY_REACH_M {
                let next = d + RAY_STEP_M;
                if !world.grid.is_navigable(offset(pose, next * c, next * s)) {
                    break;
                }
                d = next;
            }
            d.min(RAY_REACH_M) / RAY_REACH_M
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_patch_holds_the_classes_that_cover_enough_of_it() {
        // A 14 x 14 image: 2 x 2 pixels per cell. Class 3 fills the top-left cell; class 5 has
        // one pixel (25%) of the cell to its right; class 41 (out of range) is ignored.
        let mut class = vec![0u8; 14 * 14];
        for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            class[r * 14 + c] = 3;
        }
        class[2] = 5;
        class[14 * 13 + 13] = 41;
        let p = patch_classes(&class, 14);
        let cells = 49;
        assert_eq!(p[3 * cells], 1.0);
        assert_eq!(p[5 * cells + 1], 1.0);
        assert_eq!(p[5 * cells], 0.0);
        assert_eq!(p[0], 0.0, "class 0 is absent from the top-left cell");
        assert_eq!(p[cells + 1], 0.0);
        assert_eq!(p[48], 1.0, "class 0 covers 3/4 of the last cell");
        // Class 3 once, class 5 once, class 0 in cells 1 to 48.
        assert_eq!(p.iter().filter(|&&x| x == 1.0).count(), 50);
    }

    #[test]
    fn offsets_are_ahead_and_to_the_left() {
        let pose = Pose::from_yaw(Vec3::ZERO, 0.0);
        let a = offset(&pose, 2.0, 1.0);
        assert!((a - Vec3::new(-1.0, 0.0, -2.0)).length() < 1e-6, "{a}");
        let turned = Pose::from_yaw(Vec3::ZERO, std::f32::consts::FRAC_PI_2);
        let b = offset(&turned, 1.0, 0.0);
        assert!((b - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-5, "{b}");
    }
}
