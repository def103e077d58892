//! Habitat's `.navmesh` read without Detour, against the real Detour: a navmesh built by
//! Recast's WASM build with Habitat's settings from a generated house
//! (`tools/navmesh/build.mjs`), and the straight paths Detour found between 40 seeded point
//! pairs. Our reader's paths must have Detour's lengths (within 1 cm or 0.5%).

use glam::Vec3;
use sasra_nav::navmesh::NavMesh;
use std::path::Path;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn v(p: &serde_json::Value) -> Vec3 {
    let f = |i: usize| p[i].as_f64().unwrap() as f32;
    Vec3::new(f(0), f(1), f(2))
}

#[test]
fn detours_geodesic_lengths_from_the_shipped_bytes() {
    let mesh = NavMesh::read(&data("house4.navmesh")).unwrap();
    assert_eq!(mesh.version, 1);
    assert_eq!(mesh.tiles.len(), 1);
    let golden: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("house4.golden.json")).unwrap()).unwrap();
    let half = Vec3::new(2.0, 4.0, 2.0);
    let (mut reached, mut compared, mut worst) = (0, 0, 0.0f32);
    for (k, pair) in golden["pairs"].as_array().unwrap().iter().enumerate() {
        let (a, b) = (v(&pair["start"]), v(&pair["end"]));
        let start = mesh.nearest(a, half).unwrap();
        let end = mesh.nearest(b, half).unwrap();
        assert!(
            start.point.distance(a) < 1e-3,
            "pair {k}: start {a} snapped to {}",
            start.point
        );
        let ours = mesh.geodesic_distance(start, end);
        if !pair["reached"].as_bool().unwrap() {
            assert!(
                ours.is_infinite(),
                "pair {k}: Detour reaches no goal, we find {ours} m"
            );
            continue;
        }
        reached += 1;
        let theirs = pair["length"].as_f64().unwrap() as f32;
        let tolerance = 0.01f32.max(0.005 * theirs);
        if (ours - theirs).abs() <= tolerance {
            compared += 1;
            worst = worst.max((ours - theirs).abs());
        } else {
            let path = mesh.straight_path(start, end);
            panic!(
                "pair {k}: ours {ours} m, Detour's {theirs} m\nours {path:?}\nDetour's {}",
                pair["path"]
            );
        }
    }
    eprintln!("{reached} pairs reached; largest |ours - Detour's| {worst} m");
    assert!(reached >= 30, "only {reached} pairs reach their goal");
    assert_eq!(compared, reached);
}

#[test]
fn islands_cover_the_polygons_and_bad_bytes_are_named() {
    let mesh = NavMesh::read(&data("house4.navmesh")).unwrap();
    let areas = mesh.island_areas_m2();
    assert!(!areas.is_empty());
    let total: f32 = areas.iter().sum();
    assert!(total > 20.0, "{areas:?}");
    let bytes = std::fs::read(data("house4.navmesh")).unwrap();
    let err = NavMesh::parse(&bytes[..100]).unwrap_err();
    assert!(err.contains("cut short at byte"), "{err}");
    let err = NavMesh::parse(b"GLTFxxxxxxxx").unwrap_err();
    assert!(err.contains("not a navmesh"), "{err}");
    // habitat-sim's version 2: the same tiles after 56 bytes of NavMeshSettings.
    let mut v2 = bytes[..40].to_vec();
    v2[4] = 2;
    v2.extend([0u8; 56]);
    v2.extend(&bytes[40..]);
    let read = NavMesh::parse(&v2).unwrap();
    assert_eq!((read.version, &read.tiles), (2, &mesh.tiles));
    let mut v3 = bytes.clone();
    v3[4] = 3;
    assert!(NavMesh::parse(&v3).unwrap_err().contains("version 3"));
}
