use super::*;
use crate::plucker::Plucker;
use proptest::prelude::*;
use sasra_scene::{Aabb, BoxFaces, Class};

fn unit_box() -> Mesh {
    let mut m = Mesh::new();
    let b = Aabb::from_corners(Vec3::splat(-1.0), Vec3::splat(1.0));
    m.push_box(&b, BoxFaces::ALL, Class::WALL, 1, [0; 3]);
    m
}

const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

#[test]
fn axis_aligned_rays_hit_a_box_from_inside() {
    let bvh = Bvh::new(&unit_box());
    // From the centre the rays meet face centres, which lie on each face's shared diagonal.
    for origin in [Vec3::ZERO, Vec3::new(0.3, -0.2, 0.7)] {
        for d in AXES {
            let hit = bvh.intersect(origin, d, f32::INFINITY);
            let hit = hit.unwrap_or_else(|| panic!("{d} from {origin} missed"));
            let expect = 1.0 - origin.dot(d);
            assert!((hit.t - expect).abs() < 1e-6, "{d}: {}", hit.t);
        }
    }
}

#[test]
fn axis_aligned_rays_hit_a_box_from_outside() {
    let bvh = Bvh::new(&unit_box());
    for d in AXES {
        for offset in [Vec3::ZERO, Vec3::splat(0.5), Vec3::splat(1.0)] {
            // Start 5 m out along -d; `offset` across the ray (the corner case grazes edges).
            let across = offset - d * offset.dot(d);
            let origin = -d * 5.0 + across;
            let hit = bvh.intersect(origin, d, f32::INFINITY);
            assert_eq!(hit.map(|h| h.t), Some(4.0), "{d} from {origin}");
        }
    }
}

#[test]
fn rays_along_the_shared_diagonal_and_edges_hit() {
    let mut m = Mesh::new();
    // The quad z = -2, x, y in [0, 1], split along (0,0)-(1,1).
    let q = [
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::new(1.0, 0.0, -2.0),
        Vec3::new(1.0, 1.0, -2.0),
        Vec3::new(0.0, 1.0, -2.0),
    ];
    m.push_quad(q, Class::WALL, 1, [0; 3]);
    let bvh = Bvh::new(&m);
    for k in 0..=16 {
        let s = k as f32 / 16.0;
        for p in [
            Vec3::new(s, s, 0.0),
            Vec3::new(s, 0.0, 0.0),
            Vec3::new(1.0, s, 0.0),
        ] {
            let hit = bvh.intersect(p, Vec3::NEG_Z, f32::INFINITY);
            assert_eq!(hit.map(|h| h.t), Some(2.0), "ray at {p}");
        }
    }
    // A ray from the origin through points of the diagonal, oblique to it.
    for k in 1..64 {
        let s = k as f32 / 64.0;
        let d = Vec3::new(s, s, -2.0) - Vec3::new(0.1, 0.9, 0.0);
        assert!(
            bvh.intersect(Vec3::new(0.1, 0.9, 0.0), d, 2.0).is_some(),
            "{s}"
        );
    }
}

#[test]
fn a_ray_lying_in_a_face_plane_is_handled() {
    let bvh = Bvh::new(&unit_box());
    // Along the top face's plane: only edge-on triangles in the plane, and the far side faces.
    let hit = bvh.intersect(Vec3::new(-5.0, 1.0, 0.0), Vec3::X, f32::INFINITY);
    assert_eq!(hit.map(|h| h.t), Some(4.0));
    // In the plane x = 1 of the +x face: that face is edge-on, the top face's rim is hit.
    let hit = bvh.intersect(Vec3::new(1.0, 0.0, 0.0), Vec3::Y, f32::INFINITY);
    assert_eq!(hit.map(|h| h.t), Some(1.0));
}

#[test]
fn occlusion_respects_t_max_and_empty_trees_miss() {
    let bvh = Bvh::new(&unit_box());
    assert!(bvh.occluded(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 4.0));
    assert!(!bvh.occluded(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 3.9));
    assert!(!bvh.occluded(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, 100.0));
    let empty = Bvh::new(&Mesh::new());
    assert!(empty
        .intersect(Vec3::ZERO, Vec3::X, f32::INFINITY)
        .is_none());
    assert!(!empty.occluded(Vec3::ZERO, Vec3::X, f32::INFINITY));
}

#[test]
fn leaves_cover_every_triangle_once() {
    let mesh = crate::testscene::house();
    let bvh = Bvh::new(&mesh);
    let mut seen = vec![0u32; mesh.len()];
    for n in bvh.nodes.iter().filter(|n| n.is_leaf()) {
        for k in n.offset..n.offset + n.count() {
            seen[bvh.ids[k as usize] as usize] += 1;
            let t = bvh.tris[k as usize];
            assert!(t.iter().all(|p| p.cmpge(n.lo).all() && p.cmple(n.hi).all()));
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
}

/// The closest hit by testing every triangle, with the same tie rule.
fn brute_force(bvh: &Bvh, o: Vec3, d: Vec3) -> Option<(f32, u32)> {
    let mut best: Option<(f32, u32)> = None;
    for (k, tri) in bvh.tris.iter().enumerate() {
        let Some(t) = Plucker::new(tri, o).t_along(d) else {
            continue;
        };
        let id = bvh.ids[k];
        if best.is_none_or(|(bt, bid)| t < bt || (t == bt && id < bid)) {
            best = Some((t, id));
        }
    }
    best
}

fn random_mesh(seed: u64, count: usize) -> Mesh {
    let mut rng = sasra_scene::Rng::new(seed);
    let mut m = Mesh::new();
    for i in 0..count {
        let c = Vec3::new(
            rng.range_f32(-4.0, 4.0),
            rng.range_f32(-4.0, 4.0),
            rng.range_f32(-4.0, 4.0),
        );
        let mut corner = || {
            c + Vec3::new(
                rng.range_f32(-1.0, 1.0),
                rng.range_f32(-1.0, 1.0),
                rng.range_f32(-1.0, 1.0),
            )
        };
        let v = [corner(), corner(), corner()];
        m.triangles.push(sasra_scene::Triangle {
            v,
            class: Class::MISC,
            instance: i as u32,
            color: [0; 3],
        });
    }
    m
}

proptest! {
    #[test]
    fn hits_lie_on_their_triangle_and_match_brute_force(
        seed in 0u64..1000,
        o in prop::array::uniform3(-6.0f32..6.0),
        d in prop::array::uniform3(-1.0f32..1.0),
        axis in 0usize..7,
    ) {
        let mesh = random_mesh(seed, 200);
        let bvh = Bvh::new(&mesh);
        let o = Vec3::from(o);
        // Most cases get one zero component or lie along an axis, so that the slab test's
        // infinities are exercised.
        let mut d = Vec3::from(d);
        match axis {
            0 => {}
            1..=3 => d[axis - 1] = 0.0,
            _ => d *= Vec3::AXES[axis - 4],
        }
        prop_assume!(d.length() > 1e-3);
        let hit = bvh.intersect(o, d, f32::INFINITY);
        prop_assert_eq!(hit.map(|h| (h.t, h.triangle)), brute_force(&bvh, o, d));
        if let Some(h) = hit {
            let v = mesh.triangles[h.triangle as usize].v;
            let p = o + d * h.t;
            let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            let scale = 1.0 + p.abs().max_element();
            prop_assert!((p - v[0]).dot(n).abs() < 1e-4 * scale, "off the plane");
            prop_assert!(h.u >= -1e-5 && h.v >= -1e-5 && h.u + h.v <= 1.0 + 1e-5, "outside");
            let q = v[0] * (1.0 - h.u - h.v) + v[1] * h.u + v[2] * h.v;
            prop_assert!((q - p).length() < 1e-3 * scale, "barycentrics {} vs {}", q, p);
            prop_assert!(bvh.occluded(o, d, h.t));
        } else {
            prop_assert!(!bvh.occluded(o, d, f32::INFINITY));
        }
    }
}
