//! Throughput measurement for `sasra bench render` and the crate's bench target.

use crate::{CameraSpec, Outputs, Renderer};
use sasra_scene::Pose;
use std::time::Instant;

/// What [`bench()`] measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchReport {
    /// Frames rendered in the timed part.
    pub frames: usize,
    /// Wall time of the timed part (s).
    pub seconds: f64,
    pub frames_per_s: f64,
    /// The rate of the fastest pass over the poses: what the renderer does when nothing else
    /// competes for the cores (on a shared machine the mean understates it).
    pub best_frames_per_s: f64,
    /// Primary rays (pixels) per second, from the mean rate.
    pub rays_per_s: f64,
    pub width: u32,
    pub height: u32,
    /// Rayon threads the frames were rendered with.
    pub threads: usize,
}

/// Renders `poses` over and over, one frame at a time (each frame's tiles in parallel, as one
/// environment steps), for at least `min_seconds` after one warm-up pass, and reports the mean
/// rate and that of the fastest pass. The renderer (its BVH) is built by the caller, untimed.
///
/// ```
/// use sasra_render::{bench, testscene, CameraSpec, Outputs, Renderer};
/// let (renderer, poses) = (Renderer::new(&testscene::house()), testscene::poses(2));
/// let r = bench(&renderer, &poses, &CameraSpec::square(16), Outputs::DEPTH, 0.0);
/// assert!(r.frames >= 2 && r.frames_per_s > 0.0);
/// ```
pub fn bench(
    renderer: &Renderer,
    poses: &[Pose],
    spec: &CameraSpec,
    outputs: Outputs,
    min_seconds: f64,
) -> BenchReport {
    let pass = || {
        let start = Instant::now();
        for pose in poses {
            std::hint::black_box(renderer.render(pose, spec, outputs));
        }
        start.elapsed().as_secs_f64()
    };
    pass();
    let start = Instant::now();
    let (mut frames, mut best_pass_s) = (0, f64::INFINITY);
    loop {
        best_pass_s = best_pass_s.min(pass());
        frames += poses.len();
        if poses.is_empty() || start.elapsed().as_secs_f64() >= min_seconds {
            break;
        }
    }
    let seconds = start.elapsed().as_secs_f64().max(1e-9);
    BenchReport {
        frames,
        seconds,
        frames_per_s: frames as f64 / seconds,
        best_frames_per_s: poses.len() as f64 / best_pass_s.max(1e-9),
        rays_per_s: (frames * spec.pixel_count()) as f64 / seconds,
        width: spec.width,
        height: spec.height,
        threads: rayon::current_num_threads(),
    }
}
