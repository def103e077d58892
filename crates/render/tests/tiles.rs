//! The tile path against the single-ray reference, and determinism across thread counts, on
//! the synthetic house.

use glam::{Quat, Vec3};
use sasra_render::{testscene, CameraSpec, Frame, Outputs, Renderer};
use sasra_scene::{Pose, Rng};

fn spec(width: u32, height: u32) -> CameraSpec {
    CameraSpec {
        width,
        height,
        ..CameraSpec::default()
    }
}

/// Every pixel of `a` and `b` agree; both paths evaluate the same arithmetic, so exactly.
fn assert_same(a: &Frame, b: &Frame, what: &str) {
    let diff: Vec<_> = (0..a.depth_m.len())
        .filter(|&i| a.depth_m[i].to_bits() != b.depth_m[i].to_bits() || a.class[i] != b.class[i])
        .map(|i| {
            (
                i % a.width as usize,
                i / a.width as usize,
                a.depth_m[i],
                b.depth_m[i],
                a.class[i],
                b.class[i],
            )
        })
        .collect();
    assert!(
        diff.is_empty(),
        "{what}: {} pixels differ: {:?}",
        diff.len(),
        &diff[..diff.len().min(10)]
    );
    let diff: Vec<_> = (0..a.rgb.len())
        .filter(|&i| a.rgb[i] != b.rgb[i] || a.instance[i] != b.instance[i])
        .map(|i| {
            (
                i % a.width as usize,
                i / a.width as usize,
                a.depth_m[i],
                a.rgb[i],
                b.rgb[i],
                a.instance[i],
                b.instance[i],
            )
        })
        .collect();
    assert!(
        diff.is_empty(),
        "{what}: {} pixels differ: {:?}",
        diff.len(),
        &diff[..diff.len().min(10)]
    );
    assert!(a == b, "{what}: frames differ");
}

#[test]
fn tiles_equal_single_rays_on_the_house() {
    let r = Renderer::new(&testscene::house());
    let poses = testscene::poses(15);
    // 40 x 27 leaves partial tiles on both axes.
    for (i, pose) in poses.iter().enumerate() {
        let s = if i % 2 == 0 {
            spec(64, 64)
        } else {
            spec(40, 27)
        };
        let tiles = r.render(pose, &s, Outputs::ALL);
        let single = r.render_reference(pose, &s, Outputs::ALL);
        assert_same(&tiles, &single, &format!("pose {i} {pose:?}"));
    }
}

#[test]
fn tiles_equal_single_rays_from_anywhere_in_any_orientation() {
    let r = Renderer::new(&testscene::house());
    let mut rng = Rng::new(11);
    for i in 0..12 {
        // Inside and outside the house, in walls and furniture, tilted and rolled.
        let position = Vec3::new(
            rng.range_f32(-2.0, 14.0),
            rng.range_f32(-1.5, 2.0),
            rng.range_f32(-2.0, 11.0),
        );
        let axis = Vec3::new(
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
        );
        let rotation = Quat::from_axis_angle(axis.normalize_or(Vec3::Y), rng.range_f32(-3.1, 3.1));
        let pose = Pose { position, rotation };
        let s = if i % 3 == 0 {
            spec(128, 96)
        } else {
            spec(33, 47)
        };
        let tiles = r.render(&pose, &s, Outputs::ALL);
        let single = r.render_reference(&pose, &s, Outputs::ALL);
        assert_same(&tiles, &single, &format!("pose {i} {pose:?}"));
    }
}

#[test]
fn output_does_not_depend_on_thread_count() {
    let r = Renderer::new(&testscene::house());
    let poses: Vec<Pose> = testscene::poses(6);
    let s = spec(48, 40);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let one: Vec<Frame> = poses
                .iter()
                .map(|p| r.render(p, &s, Outputs::ALL))
                .collect();
            (one, r.render_batch(&poses, &s, Outputs::ALL))
        })
    };
    let (one_a, batch_a) = run(1);
    let (one_b, batch_b) = run(2);
    assert!(one_a == one_b && batch_a == batch_b && one_a == batch_a);
}
