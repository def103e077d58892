//! PLY (Stanford polygon files), the format of Habitat's Matterport3D semantic meshes.
//!
//! What the writer puts in a file, and the reader takes back exactly: `binary_little_endian
//! 1.0`, three vertices per face with `float x, y, z` and `uchar red, green, blue` (the face
//! colour, sRGB), and faces with `list uchar int vertex_indices`, `int object_id` (the instance)
//! and `uchar category_id` (the mpcat40 class id).
//!
//! The reader takes `ascii`, `binary_little_endian` and `binary_big_endian` files, properties in
//! any order and of any scalar type, skips unknown scalar and list properties and unknown
//! elements, and fan-triangulates faces with more than three vertices. Per face: the instance
//! from `object_id` (also `objectId`, `instance_id`; negative means none), else the first
//! vertex's `objectId` (as HM3D writes it), else 0; the class from `category_id` (also `class`,
//! `class_id`) when it is an mpcat40 id (0..=40), else void; the colour from face `red green
//! blue`, else the first vertex's, else the class palette colour. Float colours are read as
//! 0..1, integer colours as 0..255.
//!
//! Matterport's own `category_id` indexes its full category list, not mpcat40: ids above 40
//! read as void, and ids up to 40 as whatever mpcat40 class has that number, so such files
//! need their categories mapped to mpcat40 first.

mod header;
mod read;

pub(super) use read::read;

use crate::{write_atomic, Mesh, SceneError};
use std::path::Path;

pub(crate) fn write(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    write_faces(mesh, path, true)
}

/// Habitat's `{scan}_semantic.ply`: the same vertices, faces with `object_id` alone (the
/// instance), the header habitat-sim's `Mp3dInstanceMeshData::saveSemMeshPLY` writes.
pub(crate) fn write_object_ids(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    write_faces(mesh, path, false)
}

fn write_faces(mesh: &Mesh, path: &Path, with_class: bool) -> Result<(), SceneError> {
    let corners = mesh.len() * 3;
    if i32::try_from(corners).is_err() {
        return Err(SceneError::invalid(
            path,
            format!(
                "{} triangles are too many for PLY's int vertex indices",
                mesh.len()
            ),
        ));
    }
    let mut out = header(mesh, with_class).into_bytes();
    out.reserve(corners * 15 + mesh.len() * 18);
    for t in &mesh.triangles {
        for p in t.v {
            p.to_array()
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
            out.extend_from_slice(&t.color);
        }
    }
    for (i, t) in mesh.triangles.iter().enumerate() {
        let instance = i32::try_from(t.instance).map_err(|_| {
            SceneError::invalid(
                path,
                format!(
                    "triangle {i}: instance id {} does not fit PLY's int object_id",
                    t.instance
                ),
            )
        })?;
        out.push(3);
        for k in 0..3 {
            out.extend_from_slice(&((3 * i + k) as i32).to_le_bytes());
        }
        out.extend_from_slice(&instance.to_le_bytes());
        if with_class {
            out.push(t.class.0);
        }
    }
    write_atomic(path, &out)
}

fn header(mesh: &Mesh, with_class: bool) -> String {
    let (comment, class) = if with_class {
        (
            "comment generator sasra\n\
             comment face object_id: instance id; face category_id: mpcat40 class id (0 = void)\n",
            "property uchar category_id\n",
        )
    } else {
        ("", "")
    };
    format!(
        "ply\n\
         format binary_little_endian 1.0\n\
         {comment}\
         element vertex {}\n\
         property float x\n\
         property float y\n\
         property float z\n\
         property uchar red\n\
         property uchar green\n\
         property uchar blue\n\
         element face {}\n\
         property list uchar int vertex_indices\n\
         property int object_id\n\
         {class}\
         end_header\n",
        mesh.len() * 3,
        mesh.len()
    )
}
