//! Habitat's motion: sliding steps that never leave the navigable space, turns about +y.

use glam::{Quat, Vec3};
use proptest::prelude::*;
use sasra_nav::{apply, testhouse, Action, MotionConfig, NavConfig, NavGrid};
use sasra_scene::{Pose, Rng};
use std::sync::OnceLock;

fn p(x: f32, z: f32) -> Vec3 {
    Vec3::new(x, 0.0, z)
}

/// Grids shared by the property tests (built once).
fn grids() -> &'static [NavGrid] {
    static GRIDS: OnceLock<Vec<NavGrid>> = OnceLock::new();
    GRIDS.get_or_init(|| {
        let cfg = NavConfig::default();
        let mut houses = vec![
            testhouse::five_rooms(),
            testhouse::corridor_house(),
            testhouse::wall_room(),
        ];
        houses.extend((10..13).map(testhouse::random_house));
        let mut out: Vec<NavGrid> = houses
            .iter()
            .map(|h| NavGrid::from_house(h, &cfg).unwrap())
            .collect();
        out.push(NavGrid::from_mesh(&testhouse::five_rooms().mesh(), &cfg).unwrap());
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn steps_never_leave_the_navigable_space(
        house in 0usize..7, seed in any::<u64>(), len in 0.0f32..1.5, angle in -3.2f32..3.2,
    ) {
        let g = &grids()[house];
        let from = g.sample_navigable(&mut Rng::new(seed));
        let to = from + Vec3::new(angle.cos(), 0.0, angle.sin()) * len;
        let out = g.try_step(from, to);
        prop_assert!(g.is_navigable(out.position), "{from} -> {to}: {:?}", out);
        prop_assert_eq!(out.position.y, g.floor_y_m());
        // Detour ends at the reachable point nearest the target: never further from it than
        // the start was, so never more than twice the step from the start.
        prop_assert!(out.position.distance(to) <= from.distance(to) + 1e-4);
        prop_assert!(out.position.distance(from) <= 2.0 * len + 1e-3);
        prop_assert_eq!(out, g.try_step(from, to));
        // Habitat's test compares distances moved, not end points.
        let (asked, moved) = (from.distance_squared(to), out.position.distance_squared(from));
        prop_assert_eq!(out.collided, moved + 1e-5 < asked);
        if out.position == to {
            prop_assert!(!out.collided);
        }
    }

    #[test]
    fn walks_of_random_actions_stay_navigable(house in 0usize..7, seed in any::<u64>()) {
        let g = &grids()[house];
        let mut rng = Rng::new(seed);
        let mut pose = Pose::from_yaw(g.sample_navigable(&mut rng), rng.range_f32(-3.2, 3.2));
        let motion = MotionConfig::default();
        for _ in 0..60 {
            let a = [Action::MoveForward, Action::MoveForward, Action::TurnLeft, Action::TurnRight]
                [rng.range_usize(0, 4)];
            pose = apply(g, &pose, a, &motion).0;
            prop_assert!(g.is_navigable(pose.position));
        }
    }
}

fn room() -> NavGrid {
    NavGrid::from_house(&testhouse::open_room(4.0, 3.0), &NavConfig::default()).unwrap()
}

#[test]
fn free_steps_reach_the_target() {
    let g = room();
    let out = g.try_step(p(1.0, 1.0), p(1.2, 1.15));
    assert_eq!(out.position, p(1.2, 1.15));
    assert!(!out.collided);
}

#[test]
fn blocked_steps_slide_along_the_wall() {
    let g = room();
    // The navigable space ends at x = 0.1 (the west wall at x = 0 plus the radius).
    let head_on = g.try_step(p(0.2, 1.5), p(-0.05, 1.5));
    assert!(head_on.collided);
    assert!((head_on.position - p(0.1, 1.5)).length() < 1e-3);
    // At an angle the blocked part of the motion is dropped and the rest kept.
    let slide = g.try_step(p(0.2, 1.5), p(-0.1, 1.4));
    assert!(slide.collided);
    assert!(
        (slide.position - p(0.1, 1.4)).length() < 1e-3,
        "{}",
        slide.position
    );
    // Into a corner: stops in the corner.
    let corner = g.try_step(p(0.2, 0.2), p(0.0, -0.1));
    assert!(
        (corner.position - p(0.1, 0.1)).length() < 1e-3,
        "{}",
        corner.position
    );
    // Habitat's test is on squared distances: a sub-millimetre shortfall is no collision.
    assert!(!g.try_step(p(0.1001, 1.5), p(0.1001, 1.0)).collided);
}

#[test]
fn steps_from_off_the_space_are_snapped_and_bad_input_is_harmless() {
    let g = room();
    let out = g.try_step(p(-1.0, 1.5), p(-1.0, 1.0));
    assert!(g.is_navigable(out.position));
    let out = g.try_step(Vec3::NAN, p(1.0, 1.0));
    assert!(out.collided && out.position.is_nan());
    let out = g.try_step(p(1.0, 1.0), Vec3::new(f32::INFINITY, 0.0, 1.0));
    assert_eq!(out.position, p(1.0, 1.0));
}

#[test]
fn turns_rotate_about_up_left_positive() {
    let g = room();
    let motion = MotionConfig::default();
    let start = Pose::from_yaw(p(2.0, 1.5), 0.0);
    let (left, collided) = apply(&g, &start, Action::TurnLeft, &motion);
    assert!(!collided && left.position == start.position);
    assert!((left.yaw_rad() - 15f32.to_radians()).abs() < 1e-6);
    let (back, _) = apply(&g, &left, Action::TurnRight, &motion);
    assert!(back.rotation.angle_between(Quat::IDENTITY) < 1e-5);
    // Six left turns face -x (left of -z); twenty-four come back round.
    let mut pose = start;
    for k in 1..=24 {
        pose = apply(&g, &pose, Action::TurnLeft, &motion).0;
        if k == 6 {
            assert!((pose.forward() - Vec3::NEG_X).length() < 1e-5);
        }
    }
    assert!(pose.rotation.angle_between(start.rotation) < 1e-4);
    assert!((pose.rotation.length() - 1.0).abs() < 1e-6);
}

#[test]
fn forward_moves_a_quarter_metre_along_the_heading() {
    let g = room();
    let motion = MotionConfig::default();
    let pose = Pose::from_yaw(p(2.0, 1.5), 90f32.to_radians());
    let (moved, collided) = apply(&g, &pose, Action::MoveForward, &motion);
    assert!(!collided);
    assert!((moved.position - p(1.75, 1.5)).length() < 1e-6);
    assert_eq!(moved.rotation, pose.rotation);
    assert_eq!(apply(&g, &pose, Action::Stop, &motion), (pose, false));
}

#[test]
fn actions_have_habitat_indices_and_names() {
    for (i, a) in Action::ALL.iter().enumerate() {
        assert_eq!(a.index(), i);
        assert_eq!(Action::from_index(i), Some(*a));
    }
    let names: Vec<&str> = Action::ALL.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT"]);
}
