//! Frames per second on the synthetic house at 256 x 256, with one thread and with every core:
//! `cargo bench -p sasra-render --bench render` (plain timing through `sasra_render::bench`, no harness, so it
//! needs no extra dependency). Prints one JSON line per configuration.

use sasra_render::{bench, testscene, CameraSpec, Outputs, Renderer};

fn main() {
    let mesh = testscene::house();
    let renderer = Renderer::new(&mesh);
    let poses = testscene::poses(30);
    let spec = CameraSpec::square(256);
    let min_seconds = std::env::var("BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        for (name, outputs) in [
            ("rgb+depth+semantic", Outputs::ALL),
            ("depth", Outputs::DEPTH),
        ] {
            let r = pool.install(|| bench(&renderer, &poses, &spec, outputs, min_seconds));
            println!(
                "{{\"outputs\":\"{name}\",\"frames_per_s\":{:.1},\"best_frames_per_s\":{:.1},\"rays_per_s\":{:.0},\"width\":{},\"height\":{},\"threads\":{},\"triangles\":{}}}",
                r.frames_per_s, r.best_frames_per_s, r.rays_per_s, r.width, r.height, r.threads, mesh.len()
            );
        }
    }
}
