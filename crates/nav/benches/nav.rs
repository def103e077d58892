//! `cargo bench -p sasra-nav`: the figures `bench_nav` and `bench_expert` report on the
//! hand-built five-room house (0.05 m cells), built from its solids and from its mesh.

use sasra_nav::{bench_expert, bench_nav, testhouse, NavConfig, NavGrid};
use sasra_scene::Rng;
use std::time::Instant;

fn main() {
    let seconds: f64 = std::env::var("SASRA_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let house = testhouse::five_rooms();
    let cfg = NavConfig::default();
    let t = Instant::now();
    let Ok(grid) = NavGrid::from_house(&house, &cfg) else {
        eprintln!("the test house has no navigable space");
        return;
    };
    println!("grid from house: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let mesh = house.mesh();
    let t = Instant::now();
    if NavGrid::from_mesh(&mesh, &cfg).is_ok() {
        println!(
            "grid from mesh ({} triangles): {:.1} ms",
            mesh.len(),
            t.elapsed().as_secs_f64() * 1e3
        );
    }
    let nav = bench_nav(&grid, &mut Rng::new(1), seconds);
    println!("{nav:#?}");
    let expert = bench_expert(&grid, &mut Rng::new(2), seconds);
    println!("{expert:#?}");
}
