//! Geodesic distance: exact in open space in every direction, the hand-computed length round
//! a wall's end, paths, and the cache.

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use sasra_nav::{path_length_m, testhouse, GeodesicCache, NavConfig, NavGrid};
use sasra_scene::Rng;
use std::sync::Arc;

fn p(x: f32, z: f32) -> Vec3 {
    Vec3::new(x, 0.0, z)
}

fn grid(house: &sasra_scene::House) -> NavGrid {
    NavGrid::from_house(house, &NavConfig::default()).unwrap()
}

#[test]
fn open_room_field_is_euclidean_in_every_direction() {
    let g = grid(&testhouse::open_room(8.0, 6.0));
    let goal = p(4.0, 3.0);
    let field = g.distance_field(goal);
    let mut worst = 0.0f32;
    for deg in 0..360 {
        let dir = Vec2::from_angle((deg as f32).to_radians());
        for r in [0.05, 0.3, 1.0, 2.5] {
            let q = goal + Vec3::new(dir.x, 0.0, dir.y) * r;
            let err = (field.distance(q) - r).abs() / r;
            worst = worst.max(err);
        }
    }
    // The 8-connected metric would be 8% off at 22.5 deg; anchors make it exact.
    assert!(worst < 1e-4, "worst relative error {worst}");
    let mut rng = Rng::new(3);
    for _ in 0..2000 {
        let q = g.sample_navigable(&mut rng);
        let want = q.distance(goal);
        assert!(
            (field.distance(q) - want).abs() <= 1e-4 + 1e-3 * want,
            "{q}"
        );
    }
}

/// Length of the shortest path from `a` round a disc of radius `r` centred at `o` to the
/// top of the disc (the point `o + (0, r)`), when the disc blocks the straight way.
fn to_disc_top(a: Vec2, o: Vec2, r: f32) -> f32 {
    let d = a.distance(o);
    let to_top = Vec2::Y.angle_to(a - o).abs();
    let wrap = to_top - (r / d).acos();
    assert!(wrap > 0.0, "the straight line is not blocked");
    (d * d - r * r).sqrt() + r * wrap
}

#[test]
fn the_way_round_a_wall_end_matches_the_hand_computation() {
    // The inner wall spans x 2.95..3.05, z 0..2.5. Shrunk by the radius, its end is two
    // quarter circles of radius 0.1 centred on its corners joined by a 0.1 m flat top at
    // z = 2.6: the path wraps the first, runs along the top, wraps the second.
    let g = grid(&testhouse::wall_room());
    let r = 0.1;
    let (c1, c2) = (Vec2::new(2.95, 2.5), Vec2::new(3.05, 2.5));
    for (a, b) in [
        (Vec2::new(1.5, 1.0), Vec2::new(4.5, 1.0)),
        (Vec2::new(1.0, 0.5), Vec2::new(5.5, 1.5)),
        (Vec2::new(2.7, 0.3), Vec2::new(3.3, 2.2)),
        (Vec2::new(0.5, 2.0), Vec2::new(3.5, 0.5)),
    ] {
        // Mirror b about the wall's axis x = 3 so both halves wrap a left corner.
        let mirrored = Vec2::new(6.0 - b.x, b.y);
        let want = to_disc_top(a, c1, r) + (c2.x - c1.x) + to_disc_top(mirrored, c1, r);
        let got = g.distance_field(p(b.x, b.y)).distance(p(a.x, a.y));
        let back = g.distance_field(p(a.x, a.y)).distance(p(b.x, b.y));
        // A few cm: the grid's corner is a staircase of 5 cm cells.
        assert!((got - want).abs() < 0.03, "{a} -> {b}: {got} vs {want}");
        assert!((back - want).abs() < 0.03, "{b} -> {a}: {back} vs {want}");
        let path = g.shortest_path(p(a.x, a.y), p(b.x, b.y)).unwrap();
        assert!((path_length_m(&path) - want).abs() < 0.03);
    }
}

#[test]
fn fields_are_geodesic_on_a_house() {
    let g = grid(&testhouse::five_rooms());
    let mut rng = Rng::new(4);
    for _ in 0..40 {
        let (a, b) = (g.sample_navigable(&mut rng), g.sample_navigable(&mut rng));
        let (fa, fb) = (g.distance_field(a), g.distance_field(b));
        let (ab, ba) = (fb.distance(a), fa.distance(b));
        assert!(ab.is_finite() && ab >= a.distance(b) - 1e-4, "{a} {b}");
        // Any-angle searches are not exactly symmetric; they agree to a few cm.
        assert!((ab - ba).abs() < 0.05 + 0.005 * ab, "{a} {b}: {ab} vs {ba}");
        let path = fb.path_from(&g, a).unwrap();
        assert_eq!((path[0], *path.last().unwrap()), (a, b));
        assert!(path.windows(2).all(|w| g.line_of_sight(w[0], w[1])));
        assert!(path.iter().all(|q| q.y == g.floor_y_m()));
        let len = path_length_m(&path);
        // The path may start through a slightly worse anchor when the best one is just out of sight.
        assert!(
            len <= ab + 0.01 && len >= ab - 0.05,
            "path {len} field {ab}"
        );
    }
}

#[test]
fn the_field_is_continuous() {
    let g = grid(&testhouse::five_rooms());
    let field = g.distance_field(p(7.0, 7.5));
    // A line through the bedroom door and down the hallway.
    let (a, b) = (p(2.7, 3.0), p(2.7, 5.0));
    let n = 2000;
    let mut last = field.distance(a);
    for k in 1..=n {
        let q = a.lerp(b, k as f32 / n as f32);
        let d = field.distance(q);
        let step = a.distance(b) / n as f32;
        assert!((d - last).abs() <= step + 2e-3, "{q}: {last} -> {d}");
        last = d;
    }
}

#[test]
fn unreachable_and_off_grid_are_infinite() {
    let g = grid(&testhouse::open_room(4.0, 3.0));
    let field = g.distance_field(p(2.0, 1.5));
    assert_eq!(field.distance(p(-30.0, 1.5)), f32::INFINITY);
    assert_eq!(field.distance(Vec3::NAN), f32::INFINITY);
    let nowhere = g.distance_field(Vec3::NAN);
    assert_eq!(nowhere.distance(p(2.0, 1.5)), f32::INFINITY);
    assert!(nowhere.path_from(&g, p(2.0, 1.5)).is_none());
    // A goal off the space is snapped to it, as habitat snaps to its navmesh.
    let snapped = g.distance_field(p(2.0, -5.0));
    assert!((snapped.distance(p(2.0, 1.5)) - 1.4).abs() < 1e-3);
}

#[test]
fn the_cache_reuses_bounds_and_shares_fields() {
    let g = Arc::new(grid(&testhouse::five_rooms()));
    let cache = GeodesicCache::new(g.clone(), 3);
    let mut rng = Rng::new(6);
    let goals: Vec<Vec3> = (0..5).map(|_| g.sample_navigable(&mut rng)).collect();
    let f0 = cache.field(goals[0]);
    assert!(Arc::ptr_eq(&f0, &cache.field(goals[0])));
    for q in &goals {
        cache.field(*q);
    }
    let s = cache.stats();
    assert_eq!((s.fields, s.hits), (3, 2));
    // From many threads: the same answers as one field built alone.
    let starts: Vec<Vec3> = (0..400).map(|_| g.sample_navigable(&mut rng)).collect();
    let parallel: Vec<f32> = starts
        .par_iter()
        .enumerate()
        .map(|(k, a)| cache.geodesic_distance(*a, goals[k % goals.len()]))
        .collect();
    let alone: Vec<_> = goals.iter().map(|q| g.distance_field(*q)).collect();
    for (k, a) in starts.iter().enumerate() {
        assert_eq!(parallel[k], alone[k % goals.len()].distance(*a));
    }
    let path = cache.shortest_path(starts[0], goals[1]).unwrap();
    assert_eq!(*path.last().unwrap(), goals[1]);
}
