//! `sasra render` against an independent ray cast of the exported mesh: the test reads the OBJ
//! that `sasra scene export` wrote with its own parser and intersects every pixel's ray with
//! every triangle in f64 (no BVH, no code shared with the renderer), then compares depth to
//! within a centimetre and the semantic class pixel for pixel.

mod common;

use common::{read_png_u16, read_png_u8, sasra, temp_dir};
use std::path::Path;

struct ObjMesh {
    triangles: Vec<[[f64; 3]; 3]>,
    classes: Vec<u8>,
}

/// Reads `v x y z [r g b]`, `g <index>_<name>` / `usemtl <index>_<name>` and `f a b c` lines.
fn read_obj(path: &Path) -> ObjMesh {
    let text = std::fs::read_to_string(path).unwrap();
    let mut verts: Vec<[f64; 3]> = Vec::new();
    let mut mesh = ObjMesh {
        triangles: Vec::new(),
        classes: Vec::new(),
    };
    let mut class = 0u8;
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse().unwrap()).collect();
                verts.push([c[0], c[1], c[2]]);
            }
            Some("usemtl") | Some("g") => {
                let name = it.next().unwrap_or("");
                if let Some(idx) = name.split('_').next().and_then(|s| s.parse().ok()) {
                    class = idx;
                }
            }
            Some("f") => {
                let idx: Vec<usize> = it
                    .map(|s| s.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                for k in 1..idx.len() - 1 {
                    mesh.triangles
                        .push([verts[idx[0]], verts[idx[k]], verts[idx[k + 1]]]);
                    mesh.classes.push(class);
                }
            }
            _ => {}
        }
    }
    mesh
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Möller–Trumbore, both sides, in f64: the ray parameter of the hit.
fn intersect(o: [f64; 3], d: [f64; 3], t: &[[f64; 3]; 3]) -> Option<f64> {
    let e1 = sub(t[1], t[0]);
    let e2 = sub(t[2], t[0]);
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = sub(o, t[0]);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    let tt = dot(e2, q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && tt > 1e-9).then_some(tt)
}

/// Rotates `v` by the unit quaternion `[x, y, z, w]`.
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let u = [q[0], q[1], q[2]];
    let w = q[3];
    let t = cross(u, v);
    let t = [2.0 * t[0], 2.0 * t[1], 2.0 * t[2]];
    let c = cross(u, t);
    [
        v[0] + w * t[0] + c[0],
        v[1] + w * t[1] + c[1],
        v[2] + w * t[2] + c[2],
    ]
}

#[test]
fn depth_and_semantics_match_an_independent_cast_of_the_exported_mesh() {
    let dir = temp_dir("render_matches_mesh");
    let house = dir.join("house");
    sasra(&[
        "scene",
        "gen",
        "--seed",
        "11",
        "--out",
        house.to_str().unwrap(),
    ]);
    let obj = dir.join("house.obj");
    sasra(&[
        "scene",
        "export",
        house.to_str().unwrap(),
        "--out",
        obj.to_str().unwrap(),
    ]);
    let mesh = read_obj(&obj);
    assert!(mesh.triangles.len() > 1000);

    // A standing point: the centre of the first room in house.json.
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(house.join("house.json")).unwrap()).unwrap();
    let rect = &layout["rooms"][0]["rect"];
    let cx = (rect["x0"].as_f64().unwrap() + rect["x1"].as_f64().unwrap()) / 2.0;
    let cz = (rect["z0"].as_f64().unwrap() + rect["z1"].as_f64().unwrap()) / 2.0;
    // A yaw of 30 degrees: rays are not aligned with the walls.
    let half = 15f64.to_radians();
    let q = [0.0, half.sin(), 0.0, half.cos()];
    let size = 48u32;
    let out = dir.join("frame");
    sasra(&[
        "render",
        house.to_str().unwrap(),
        "--position",
        &format!("{cx},0,{cz}"),
        "--rotation",
        &format!("{},{},{},{}", q[0], q[1], q[2], q[3]),
        "--size",
        &size.to_string(),
        "--anywhere",
        "--out",
        out.to_str().unwrap(),
    ]);
    let depth_mm = read_png_u16(&out.join("depth.png"));
    let class = read_png_u8(&out.join("semantic.png"));

    let eye = [cx, 1.25, cz];
    let mut class_mismatch = 0;
    for row in 0..size {
        for col in 0..size {
            let x = ((col as f64 + 0.5) / size as f64 * 2.0 - 1.0) * 1.0;
            let y = (1.0 - (row as f64 + 0.5) / size as f64 * 2.0) * 1.0;
            let d = rotate(q, [x, y, -1.0]);
            let best = mesh
                .triangles
                .iter()
                .zip(&mesh.classes)
                .filter_map(|(t, c)| intersect(eye, d, t).map(|tt| (tt, *c)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let (want_depth, want_class) = best.map_or((0.0, 0), |(t, c)| (t.min(10.0), c));
            let i = (row * size + col) as usize;
            let got_m = depth_mm[i] as f64 / 1000.0;
            assert!(
                (got_m - want_depth).abs() <= 0.01,
                "pixel ({col}, {row}): depth {got_m} m, independent cast {want_depth} m"
            );
            if class[i] != want_class {
                class_mismatch += 1;
            }
        }
    }
    // Ties between two faces at one depth (a box edge seen exactly) may pick either class.
    assert!(
        class_mismatch <= (size * size / 200) as usize,
        "{class_mismatch} semantic pixels disagree"
    );
}
