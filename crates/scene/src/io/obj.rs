//! Wavefront OBJ, with its materials in a `.mtl` file beside it.
//!
//! What the writer puts in a file, and the reader takes back exactly:
//!
//! - `o inst_{id}` whenever the instance changes; then `g {id}_{name}` and `usemtl {id}_{name}`
//!   (`g 14_plant`, `usemtl 14_plant`) whenever the class changes or a new object starts, so a
//!   tool that scopes materials to objects still sees each face's class;
//! - per run of faces, its vertices as `v x y z r g b`, the face colour in sRGB as 0..1 floats
//!   (the widely read vertex-colour extension), positions printed as the shortest decimal that
//!   parses back to the same `f32`; then its faces `f a b c`, 1-based, three vertices each;
//! - `mtllib {stem}.mtl`, which holds a `newmtl {id}_{name}` with `Kd` the class's palette colour
//!   for every class present.
//!
//! The reader takes foreign files too: `v` with or without colours, faces `v`, `v/vt`, `v//vn`,
//! `v/vt/vn` with negative (relative) indices, polygons fan-triangulated, comments, blank lines
//! and `\r\n`. A face's class comes from the current `usemtl` if it names a class (see
//! [`super::label::parse_class_label`]), else the current `g`, else void; its instance from
//! the current `o inst_{id}` (or `o instance_{id}`), else 0; its colour from its first vertex,
//! else the material's `Kd` in the `.mtl` (missing `.mtl` files are skipped), else the class
//! palette colour.

mod read;

pub(super) use read::read;

use super::label::class_label;
use super::runs;
use crate::{write_atomic, Mesh, SceneError};
use std::path::Path;

pub(crate) fn write(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    let mtl = path.with_extension("mtl");
    let mtl_name = mtl
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    write_atomic(&mtl, materials(mesh).as_bytes())?;
    write_atomic(path, geometry(mesh, &mtl_name).as_bytes())
}

fn materials(mesh: &Mesh) -> String {
    let mut out = String::from("# sasra materials: one per mpcat40 class, Kd its palette colour\n");
    for class in mesh.classes() {
        out += &format!(
            "newmtl {}\nKd {}\n",
            class_label(class),
            unit_rgb(class.color())
        );
    }
    out
}

fn geometry(mesh: &Mesh, mtllib: &str) -> String {
    let mut out = format!(
        "# sasra mesh, {} triangles. g/usemtl {{id}}_{{name}}: mpcat40 class; \
         o inst_{{id}}: instance; v x y z r g b: face colour (sRGB, 0..1)\nmtllib {mtllib}\n",
        mesh.len()
    );
    let mut previous = None;
    let mut next_vertex = 1;
    for faces in runs(mesh.len(), |i| {
        (mesh.triangles[i].class, mesh.triangles[i].instance)
    }) {
        let faces = &mesh.triangles[faces];
        let (class, instance) = (faces[0].class, faces[0].instance);
        if previous.map(|(_, i)| i) != Some(instance) {
            out += &format!("o inst_{instance}\n");
            previous = None;
        }
        if previous.map(|(c, _)| c) != Some(class) {
            let label = class_label(class);
            out += &format!("g {label}\nusemtl {label}\n");
        }
        previous = Some((class, instance));
        for t in faces {
            let rgb = unit_rgb(t.color);
            t.v.iter()
                .for_each(|p| out += &format!("v {} {} {} {rgb}\n", p.x, p.y, p.z));
        }
        for _ in faces {
            let v = next_vertex;
            out += &format!("f {v} {} {}\n", v + 1, v + 2);
            next_vertex += 3;
        }
    }
    out
}

/// A colour as three 0..1 floats; four decimals are enough for every byte to read back exactly.
fn unit_rgb(c: [u8; 3]) -> String {
    let [r, g, b] = c.map(|x| f32::from(x) / 255.0);
    format!("{r:.4} {g:.4} {b:.4}")
}
