//! Export then import gives back the same triangles, in every format.

use glam::{Quat, Vec3};
use proptest::prelude::*;
use sasra_scene::{io, Aabb, BoxFaces, Class, Mesh, Triangle};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

const FORMATS: [&str; 4] = ["glb", "gltf", "obj", "ply"];

/// A fresh directory per call, so parallel tests never share files.
fn temp_dir(name: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("sasra-io-rt-{}-{n}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Boxes of several classes, instances and colours, classes interleaved so that face order
/// matters, plus a rotated triangle with awkward coordinates and a degenerate one.
fn sample() -> Mesh {
    let mut m = Mesh::new();
    let boxes = [
        (
            Vec3::new(-1.5, 0.0, 2.0),
            Vec3::new(0.25, 3.0, 5.125),
            Class::WALL,
            1,
            [200, 180, 160],
        ),
        (
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(0.7, 0.9, 1.1),
            Class::TABLE,
            7,
            [10, 20, 30],
        ),
        (
            Vec3::splat(-1e-3),
            Vec3::splat(1e4),
            Class::PLANT,
            1 << 24,
            [0, 255, 1],
        ),
        (Vec3::ZERO, Vec3::ONE, Class::WALL, 2, [255, 255, 255]),
    ];
    for (lo, hi, class, instance, color) in boxes {
        let b = Aabb::from_corners(lo, hi);
        m.push_box(&b, BoxFaces::ALL, class, instance, color);
    }
    let rotation = Quat::from_euler(glam::EulerRot::YXZ, 0.3, -1.1, 2.9);
    let awkward = [
        Vec3::new(0.1, 1.0 / 3.0, -1e-7),
        Vec3::new(-0.0, 7e-39, 12345.679),
        Vec3::new(3.5e20, -2.0, 0.3),
    ];
    m.triangles.push(Triangle {
        v: awkward.map(|p| rotation * p),
        class: Class::MISC,
        instance: 0,
        color: [1, 2, 3],
    });
    m.triangles.push(Triangle {
        v: [Vec3::new(-0.0, 1.0, 2.0); 3],
        class: Class::VOID,
        instance: 99,
        color: [0, 0, 0],
    });
    m
}

fn bits(m: &Mesh) -> Vec<([u32; 9], u8, u32, [u8; 3])> {
    m.triangles
        .iter()
        .map(|t| {
            let p = t.v.map(|p| p.to_array().map(f32::to_bits));
            let flat = [p[0], p[1], p[2]].concat().try_into().unwrap();
            (flat, t.class.0, t.instance, t.color)
        })
        .collect()
}

/// Compares face by face, so a failure shows the first face that differs, not two whole meshes.
fn assert_same(back: &Mesh, mesh: &Mesh, ext: &str) {
    let (a, b) = (bits(back), bits(mesh));
    if let Some(i) = (0..a.len().min(b.len())).find(|i| a[*i] != b[*i]) {
        panic!(
            "{ext}: face {i} differs: {:?} != {:?}",
            back.triangles[i], mesh.triangles[i]
        );
    }
    assert_eq!(a.len(), b.len(), "{ext}: face count");
}

fn round_trip(mesh: &Mesh, ext: &str) -> Mesh {
    let dir = temp_dir(ext);
    let path = dir.join(format!("scene.{ext}"));
    io::export(mesh, &path).unwrap_or_else(|e| panic!("export {ext}: {e}"));
    let back = io::import(&path).unwrap_or_else(|e| panic!("import {ext}: {e}"));
    // The property test makes hundreds of these.
    std::fs::remove_dir_all(&dir).ok();
    back
}

#[test]
fn every_format_round_trips_exactly() {
    let mesh = sample();
    for ext in FORMATS {
        assert_same(&round_trip(&mesh, ext), &mesh, ext);
    }
}

#[test]
fn gltf_json_follows_the_documented_layout() {
    let path = temp_dir("layout").join("scene.gltf");
    io::export(&sample(), &path).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(doc["asset"]["generator"], "sasra");
    let names: Vec<&str> = doc["materials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["0_void", "1_wall", "5_table", "14_plant", "40_misc"]
    );
    // wall, table, plant, wall again, misc, void: one primitive per run of one class.
    let prims = doc["meshes"][0]["primitives"].as_array().unwrap();
    let classes: Vec<u64> = prims
        .iter()
        .map(|p| p["extras"]["mpcat40_class"].as_u64().unwrap())
        .collect();
    assert_eq!(classes, [1, 5, 14, 1, 40, 0]);
    assert_eq!(prims[2]["extras"]["mpcat40_name"], "plant");
    assert_eq!(prims[2]["material"], 3);
    let position = &doc["accessors"][prims[1]["attributes"]["POSITION"].as_u64().unwrap() as usize];
    assert_eq!(position["min"], serde_json::json!([0.1f32, 0.2f32, 0.3f32]));
    assert_eq!(position["max"], serde_json::json!([0.7f32, 0.9f32, 1.1f32]));
    for attr in ["NORMAL", "COLOR_0", "_CLASS", "_INSTANCE"] {
        assert!(prims[0]["attributes"].get(attr).is_some(), "{attr}");
    }
    let mut end = 0;
    for view in doc["bufferViews"].as_array().unwrap() {
        assert_eq!(view["byteOffset"].as_u64().unwrap() % 4, 0);
        end = end.max(view["byteOffset"].as_u64().unwrap() + view["byteLength"].as_u64().unwrap());
    }
    assert_eq!(doc["buffers"][0]["byteLength"].as_u64(), Some(end));
    assert!(doc["buffers"][0]["uri"]
        .as_str()
        .unwrap()
        .starts_with("data:application/octet-stream;base64,"));
}

#[test]
fn glb_chunks_are_aligned_and_sized() {
    let path = temp_dir("glb").join("scene.glb");
    io::export(&sample(), &path).unwrap();
    let b = std::fs::read(&path).unwrap();
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), b.len());
    let json_len = u32_at(12);
    assert_eq!((json_len % 4, &b[16..20]), (0, &b"JSON"[..]));
    let bin_at = 20 + json_len;
    assert_eq!(&b[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_at + 8 + u32_at(bin_at), b.len());
}

#[test]
fn obj_names_groups_materials_and_objects() {
    let path = temp_dir("obj").join("scene.obj");
    io::export(&sample(), &path).unwrap();
    let obj = std::fs::read_to_string(&path).unwrap();
    let mtl = std::fs::read_to_string(path.with_extension("mtl")).unwrap();
    for line in [
        "mtllib scene.mtl",
        "o inst_7",
        "g 14_plant",
        "usemtl 14_plant",
        "o inst_16777216",
        "f 1 2 3",
    ] {
        assert!(obj.lines().any(|l| l == line), "{line}");
    }
    // The plant palette colour #8ca252.
    assert!(
        mtl.contains("newmtl 14_plant\nKd 0.5490 0.6353 0.3216\n"),
        "{mtl}"
    );
}

#[test]
fn ply_header_is_habitat_style() {
    let path = temp_dir("ply").join("scene.ply");
    io::export(&sample(), &path).unwrap();
    let b = std::fs::read(&path).unwrap();
    let text = String::from_utf8_lossy(&b);
    for line in [
        "format binary_little_endian 1.0",
        "property list uchar int vertex_indices",
        "property int object_id",
        "property uchar category_id",
        "property uchar red",
    ] {
        assert!(text.lines().any(|l| l == line), "{line}");
    }
}

fn triangle() -> impl Strategy<Value = Triangle> {
    let coord = any::<f32>().prop_filter("finite", |x| x.is_finite());
    let point = [coord.clone(), coord.clone(), coord].prop_map(Vec3::from_array);
    (
        [point.clone(), point.clone(), point],
        0u8..=40,
        0u32..=1 << 24,
        any::<[u8; 3]>(),
    )
        .prop_map(|(v, class, instance, color)| Triangle {
            v,
            class: Class(class),
            instance,
            color,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_triangles_round_trip(triangles in prop::collection::vec(triangle(), 1..20)) {
        let mesh = Mesh { triangles };
        for ext in FORMATS {
            assert_same(&round_trip(&mesh, ext), &mesh, ext);
        }
    }
}
