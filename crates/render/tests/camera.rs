//! Known-answer tests of the camera conventions: each expected value follows from the pinhole
//! geometry by hand (a wall 3 m ahead reads 3.0 at every pixel, corners included, because
//! depth is measured along the optical axis).

use glam::Vec3;
use sasra_render::{CameraSpec, Frame, Outputs, Renderer};
use sasra_scene::{Aabb, BoxFaces, Class, Mesh, Pose};
use std::f32::consts::FRAC_PI_2;

fn boxes(list: &[(Vec3, Vec3, Class)]) -> Renderer {
    let mut mesh = Mesh::new();
    for (i, (lo, hi, class)) in list.iter().enumerate() {
        let b = Aabb::from_corners(*lo, *hi);
        mesh.push_box(&b, BoxFaces::ALL, *class, i as u32 + 1, [200, 150, 100]);
    }
    Renderer::new(&mesh)
}

fn at_origin(yaw_rad: f32) -> Pose {
    Pose::from_yaw(Vec3::ZERO, yaw_rad)
}

fn spec(width: u32, height: u32) -> CameraSpec {
    CameraSpec {
        width,
        height,
        ..CameraSpec::default()
    }
}

/// Pixels (col, row) whose class is `class`.
fn pixels_of(frame: &Frame, class: Class) -> Vec<(u32, u32)> {
    (0..frame.height)
        .flat_map(|row| (0..frame.width).map(move |col| (col, row)))
        .filter(|&(col, row)| frame.class[frame.index(col, row)] == class.0)
        .collect()
}

#[test]
fn a_wall_ahead_reads_its_z_depth_at_every_pixel() {
    let wall = (
        Vec3::new(-50.0, -50.0, -4.0),
        Vec3::new(50.0, 50.0, -3.0),
        Class::WALL,
    );
    let r = boxes(&[wall]);
    for (w, h) in [(256, 256), (37, 23), (2, 2)] {
        let f = r.render(&at_origin(0.0), &spec(w, h), Outputs::ALL);
        assert!(f.depth_m.iter().all(|&d| d == 3.0), "{w}x{h}");
        assert!(f.class.iter().all(|&c| c == Class::WALL.0));
        assert!(f.instance.iter().all(|&i| i == 1));
        assert!(f.rgb.iter().all(|&c| c != [0; 3]));
    }
}

#[test]
fn turning_left_sees_the_wall_at_negative_x() {
    let wall = (
        Vec3::new(-4.0, -50.0, -50.0),
        Vec3::new(-3.0, 50.0, 50.0),
        Class::DOOR,
    );
    let r = boxes(&[wall]);
    let f = r.render(&at_origin(FRAC_PI_2), &spec(64, 48), Outputs::ALL);
    assert!(
        f.depth_m.iter().all(|&d| (d - 3.0).abs() < 1e-5),
        "{:?}",
        &f.depth_m[..4]
    );
    assert!(f.class.iter().all(|&c| c == Class::DOOR.0));
    let ahead = r.render(&at_origin(0.0), &spec(64, 48), Outputs::SEMANTIC);
    let centre = ahead.index(32, 24);
    assert_eq!(
        ahead.class[centre], 0,
        "facing -z the wall is only at the left edge"
    );
}

#[test]
fn image_orientation_right_is_right_and_row_zero_is_the_top() {
    let right = (
        Vec3::new(1.0, 1.0, -4.5),
        Vec3::new(2.0, 1.5, -3.5),
        Class::CHAIR,
    );
    let above = (
        Vec3::new(-0.5, 2.5, -4.5),
        Vec3::new(0.5, 3.0, -3.5),
        Class::LIGHTING,
    );
    let r = boxes(&[right, above]);
    let f = r.render(&at_origin(0.0), &spec(64, 64), Outputs::SEMANTIC);
    let chair = pixels_of(&f, Class::CHAIR);
    let lamp = pixels_of(&f, Class::LIGHTING);
    assert!(!chair.is_empty() && !lamp.is_empty());
    assert!(chair.iter().all(|&(col, _)| col >= 32), "{chair:?}");
    assert!(lamp.iter().all(|&(_, row)| row < 32), "{lamp:?}");
}

#[test]
fn the_floor_fills_the_bottom_rows() {
    let floor = (
        Vec3::new(-50.0, -0.1, -50.0),
        Vec3::new(50.0, 0.0, 50.0),
        Class::FLOOR,
    );
    let r = boxes(&[floor]);
    let f = r.render(&at_origin(0.3), &spec(32, 32), Outputs::ALL);
    let floor_px = pixels_of(&f, Class::FLOOR);
    assert!(floor_px.iter().all(|&(_, row)| row >= 16));
    assert_eq!(floor_px.len(), 32 * 16);
    // A floor pixel's depth: the camera is 1.25 m up, the ray drops y per unit depth.
    let s = spec(32, 32);
    let drop = -s.ray_in_camera(0, 31).y;
    let d = f.depth_m[f.index(0, 31)];
    assert!((d - (1.25 / drop).min(10.0)).abs() < 1e-4, "{d}");
}

#[test]
fn misses_read_zero_everywhere() {
    let r = boxes(&[]);
    let f = r.render(&at_origin(0.0), &spec(16, 16), Outputs::ALL);
    assert!(f.depth_m.iter().all(|&d| d == 0.0));
    assert!(f.class.iter().all(|&c| c == 0) && f.instance.iter().all(|&i| i == 0));
    assert!(f.rgb.iter().all(|&c| c == [0; 3]));
    assert!(f.depth_normalized().iter().all(|&d| d == 0.0));
}

#[test]
fn depth_is_clipped_at_ten_metres() {
    let wall = (
        Vec3::new(-500.0, -500.0, -16.0),
        Vec3::new(500.0, 500.0, -15.0),
        Class::WALL,
    );
    let r = boxes(&[wall]);
    let f = r.render(&at_origin(0.0), &spec(16, 16), Outputs::ALL);
    assert!(f.depth_m.iter().all(|&d| d == 10.0));
    assert!(f.depth_normalized().iter().all(|&d| d == 1.0));
    assert!(
        f.class.iter().all(|&c| c == Class::WALL.0),
        "the class is still seen"
    );
}

#[test]
fn only_the_requested_buffers_are_filled() {
    let r = boxes(&[]);
    let f = r.render(&at_origin(0.0), &spec(8, 8), Outputs::DEPTH);
    assert_eq!(
        (
            f.depth_m.len(),
            f.rgb.len(),
            f.class.len(),
            f.instance.len()
        ),
        (64, 0, 0, 0)
    );
    let f = r.render(&at_origin(0.0), &spec(8, 8), Outputs::SEMANTIC);
    assert_eq!(
        (
            f.depth_m.len(),
            f.rgb.len(),
            f.class.len(),
            f.instance.len()
        ),
        (0, 0, 64, 64)
    );
}
