//! Writing glTF: the vertex data as one buffer, and the JSON that describes it.

use super::{linear_from_srgb, CLASS_ATTRIBUTE, INSTANCE_ATTRIBUTE, MAX_EXACT_ID};
use crate::io::{base64, label::class_label, runs};
use crate::{write_atomic, Aabb, Class, Mesh, SceneError, Triangle};
use glam::Vec3;
use serde_json::{json, Map, Value};
use std::ops::Range;
use std::path::Path;

const ARRAY_BUFFER: u32 = 34962;
const FLOAT: u32 = 5126;
const TRIANGLES: u32 = 4;

/// The vertex attributes (name, accessor type, bytes per vertex), each in its own buffer view,
/// laid out in this order. Every size is a multiple of four, so every view starts aligned.
const ATTRIBUTES: [(&str, &str, usize); 5] = [
    ("POSITION", "VEC3", 12),
    ("NORMAL", "VEC3", 12),
    ("COLOR_0", "VEC3", 12),
    (CLASS_ATTRIBUTE, "SCALAR", 4),
    (INSTANCE_ATTRIBUTE, "SCALAR", 4),
];

pub(crate) fn write_glb(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    let bin = vertex_data(mesh, path)?;
    let json = serde_json::to_vec(&document(mesh, bin.len(), None))
        .map_err(|e| SceneError::invalid(path, format!("cannot serialise glTF JSON: {e}")))?;
    let glb = glb(&json, &bin)
        .ok_or_else(|| SceneError::invalid(path, "mesh too large for a GLB file (over 4 GiB)"))?;
    write_atomic(path, &glb)
}

pub(crate) fn write_gltf(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    let bin = vertex_data(mesh, path)?;
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&bin)
    );
    let text = serde_json::to_string_pretty(&document(mesh, bin.len(), Some(uri)))
        .map_err(|e| SceneError::invalid(path, format!("cannot serialise glTF JSON: {e}")))?;
    write_atomic(path, text.as_bytes())
}

/// Every attribute of every face corner, attribute by attribute (see [`ATTRIBUTES`]).
fn vertex_data(mesh: &Mesh, path: &Path) -> Result<Vec<u8>, SceneError> {
    let corners = mesh.len() * 3;
    let mut views: [Vec<u8>; 5] = ATTRIBUTES.map(|(_, _, size)| Vec::with_capacity(corners * size));
    for (i, t) in mesh.triangles.iter().enumerate() {
        if t.instance > MAX_EXACT_ID {
            return Err(SceneError::invalid(
                path,
                format!(
                    "triangle {i}: instance id {} is over {MAX_EXACT_ID}, the largest a glTF \
                     FLOAT attribute holds exactly",
                    t.instance
                ),
            ));
        }
        push_corners(&mut views, t);
    }
    Ok(views.concat())
}

fn push_corners(views: &mut [Vec<u8>; 5], t: &Triangle) {
    let normal = t.normal().normalize_or(Vec3::Z).to_array();
    let color = t.color.map(linear_from_srgb);
    let labels = [[f32::from(t.class.0)], [t.instance as f32]];
    for p in t.v {
        let values: [&[f32]; 5] = [&p.to_array(), &normal, &color, &labels[0], &labels[1]];
        for (view, values) in views.iter_mut().zip(values) {
            values
                .iter()
                .for_each(|x| view.extend_from_slice(&x.to_le_bytes()));
        }
    }
}

/// The glTF JSON for `mesh`, its buffer `byte_length` long, embedded at `uri` or else in the
/// GLB binary chunk.
fn document(mesh: &Mesh, byte_length: usize, uri: Option<String>) -> Value {
    let classes = mesh.classes();
    let mut accessors = Vec::new();
    let primitives: Vec<Value> = runs(mesh.len(), |i| mesh.triangles[i].class)
        .into_iter()
        .map(|faces| primitive(mesh, faces, &classes, &mut accessors))
        .collect();
    let mut buffer = json!({ "byteLength": byte_length });
    if let Some(uri) = uri {
        buffer["uri"] = uri.into();
    }
    json!({
        "asset": { "version": "2.0", "generator": "sasra" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "name": "scene" }],
        "meshes": [{ "name": "scene", "primitives": primitives }],
        "materials": classes.iter().map(|c| material(*c)).collect::<Vec<_>>(),
        "buffers": [buffer],
        "bufferViews": buffer_views(mesh.len() * 3),
        "accessors": accessors,
    })
}

fn buffer_views(corners: usize) -> Vec<Value> {
    let mut offset = 0;
    ATTRIBUTES
        .iter()
        .map(|(_, _, size)| {
            let view = json!({
                "buffer": 0,
                "byteOffset": offset,
                "byteLength": corners * size,
                // Required: every primitive's accessor shares this view.
                "byteStride": size,
                "target": ARRAY_BUFFER,
            });
            offset += corners * size;
            view
        })
        .collect()
}

/// One primitive for `faces` (all of one class), pushing its accessors.
fn primitive(
    mesh: &Mesh,
    faces: Range<usize>,
    classes: &[Class],
    accessors: &mut Vec<Value>,
) -> Value {
    let class = mesh.triangles[faces.start].class;
    let mut attributes = Map::new();
    for (view, (name, kind, size)) in ATTRIBUTES.iter().enumerate() {
        let mut accessor = json!({
            "bufferView": view,
            "byteOffset": faces.start * 3 * size,
            "componentType": FLOAT,
            "count": faces.len() * 3,
            "type": kind,
        });
        if *name == "POSITION" {
            let b = bounds(&mesh.triangles[faces.clone()]);
            accessor["min"] = json!(b.min.to_array());
            accessor["max"] = json!(b.max.to_array());
        }
        attributes.insert(name.to_string(), accessors.len().into());
        accessors.push(accessor);
    }
    json!({
        "attributes": attributes,
        "material": classes.binary_search(&class).unwrap_or_default(),
        "mode": TRIANGLES,
        "extras": { "mpcat40_class": class.0, "mpcat40_name": class.name() },
    })
}

fn bounds(triangles: &[Triangle]) -> Aabb {
    let mut b = Aabb::empty();
    triangles.iter().flat_map(|t| t.v).for_each(|p| b.grow(p));
    b
}

/// A white material per class: viewers multiply `COLOR_0` by the base colour, so white shows
/// each face's own colour; the class's palette colour travels in `extras`.
fn material(class: Class) -> Value {
    json!({
        "name": class_label(class),
        "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 1.0,
        },
        "doubleSided": true,
        "extras": {
            "mpcat40_class": class.0,
            "mpcat40_name": class.name(),
            "mpcat40_color": class.color(),
        },
    })
}

/// A GLB container: the JSON chunk padded with spaces, the binary chunk with zeros, as the
/// spec requires. `None` when it would pass the format's 4 GiB limit.
fn glb(json: &[u8], bin: &[u8]) -> Option<Vec<u8>> {
    let total = 12 + 8 + json.len().next_multiple_of(4) + 8 + bin.len().next_multiple_of(4);
    let total = u32::try_from(total).ok()?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    chunk(&mut out, b"JSON", json, b' ');
    chunk(&mut out, b"BIN\0", bin, 0);
    Some(out)
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8], pad: u8) {
    let len = data.len().next_multiple_of(4);
    out.extend_from_slice(&(len as u32).to_le_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.resize(out.len() + len - data.len(), pad);
}
