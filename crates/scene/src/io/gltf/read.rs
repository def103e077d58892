//! Reading glTF: buffers, the node hierarchy, and each primitive's labelled triangles.

use super::accessor::{self, Values};
use super::image::Decoded;
use super::{srgb_from_linear, CLASS_ATTRIBUTE, INSTANCE_ATTRIBUTE};
use crate::io::{base64, label::parse_class_label};
use crate::{Class, Mesh, SceneError, Triangle};
use crate::{TextureSet, TexturedFace};
use ::gltf::buffer::Source;
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::{Document, Gltf, Node, Primitive};
use glam::{Mat4, Vec2, Vec3};
use std::path::Path;

/// The mesh of a glTF file, its base colour textures (when a face has one), and a warning per
/// kind of primitive that was skipped (points and lines carry no surface to see or walk on).
pub(crate) fn read(path: &Path) -> Result<(Mesh, Vec<String>, Option<TextureSet>), SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::io(path, e))?;
    let mut gltf = parse(&bytes).map_err(|m| SceneError::invalid(path, m))?;
    let buffers = load_buffers(&mut gltf, path)?;
    let placed = placed_meshes(&gltf.document).map_err(|m| SceneError::invalid(path, m))?;
    let mut mesh = Mesh::new();
    let mut skipped: std::collections::BTreeMap<String, usize> = Default::default();
    let mut textures = Textures {
        decoded: Decoded::default(),
        faces: Vec::new(),
        path,
    };
    for (m, world_from_mesh) in placed {
        for prim in m.primitives() {
            let read = read_primitive(&prim, world_from_mesh, &buffers, &mut mesh, &mut textures)
                .map_err(|e| {
                let name = m.name().map(|n| format!(" ({n:?})")).unwrap_or_default();
                let at = format!("mesh {}{name}, primitive {}", m.index(), prim.index());
                SceneError::invalid(path, format!("{at}: {e}"))
            })?;
            if let Read::Skipped(mode) = read {
                *skipped.entry(mode).or_default() += 1;
            }
        }
    }
    let warnings = skipped
        .into_iter()
        .map(|(mode, n)| {
            format!(
                "{}: skipped {n} primitive{} of mode {mode} (only triangles are surfaces)",
                path.display(),
                if n == 1 { "" } else { "s" }
            )
        })
        .collect();
    let set = if textures.faces.iter().any(Option::is_some) {
        Some(TextureSet {
            textures: textures.decoded.textures,
            faces: textures.faces,
        })
    } else {
        None
    };
    Ok((mesh, warnings, set))
}

/// The textures being read, and per triangle so far the one it samples.
struct Textures<'a> {
    decoded: Decoded,
    faces: Vec<Option<TexturedFace>>,
    path: &'a Path,
}

impl Textures<'_> {
    /// The texture `prim`'s material samples (with its `TEXCOORD_n`), if it has one.
    fn of(
        &mut self,
        prim: &Primitive,
        buffers: &[Vec<u8>],
        count: usize,
    ) -> Result<Option<(u32, Vec<Vec2>)>, String> {
        let pbr = prim.material().pbr_metallic_roughness();
        let Some(info) = pbr.base_color_texture() else {
            return Ok(None);
        };
        let set = info.tex_coord();
        let name = format!("TEXCOORD_{set}");
        let Some(uv) = attribute(
            prim,
            buffers,
            Semantic::TexCoords(set),
            &name,
            &[2],
            Some(count),
        )?
        else {
            return Err(format!(
                "its material's base colour texture reads {name}, which the primitive lacks"
            ));
        };
        let [r, g, b, _] = pbr.base_color_factor();
        let index = self
            .decoded
            .get(&info.texture(), [r, g, b], buffers, self.path)?;
        let uv = uv
            .elements()
            .map(|e| Vec2::new(e[0] as f32, e[1] as f32))
            .collect();
        Ok(Some((index, uv)))
    }
}

/// Extensions a file may require and still have its surfaces read right: they change shading
/// only, and the reader takes a material's colour factor and nothing else.
const READABLE_REQUIRED: [&str; 2] = ["KHR_materials_unlit", "KHR_texture_transform"];

/// A file that requires an extension we do not read cannot be read correctly (compressed
/// geometry, say): refuse it, naming the extension.
fn check_required_extensions(required: &[String]) -> Result<(), String> {
    let unknown: Vec<&str> = required
        .iter()
        .map(String::as_str)
        .filter(|e| !READABLE_REQUIRED.contains(e))
        .collect();
    if unknown.is_empty() {
        return Ok(());
    }
    Err(format!(
        "requires the glTF extension{} {}, which sasra does not read (it reads core glTF 2.0, {})",
        if unknown.len() == 1 { "" } else { "s" },
        unknown.join(", "),
        READABLE_REQUIRED.join(" and ")
    ))
}

/// What became of one primitive.
enum Read {
    Triangles,
    /// Points or lines, by the mode's name.
    Skipped(String),
}

/// The file parsed and validated. Required extensions are checked first, by name: `gltf`'s own
/// validation refuses every one its features do not enable, even those that change shading only.
fn parse(bytes: &[u8]) -> Result<Gltf, String> {
    if bytes.starts_with(b"glTF") {
        check_glb_header(bytes)?;
    }
    let invalid = |e: ::gltf::Error| format!("not a valid glTF file: {e}");
    let raw = Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    let mut root = raw.document.into_json();
    check_required_extensions(&root.extensions_required)?;
    root.extensions_required
        .retain(|e| !READABLE_REQUIRED.contains(&e.as_str()));
    root.extensions_used
        .retain(|e| !READABLE_REQUIRED.contains(&e.as_str()));
    let document = Document::from_json(root).map_err(invalid)?;
    Ok(Gltf {
        document,
        blob: raw.blob,
    })
}

/// `gltf` 1.4 subtracts the header size from the declared length before checking it, which
/// overflows on a declared length under 12; check here first.
fn check_glb_header(bytes: &[u8]) -> Result<(), String> {
    let declared = bytes
        .get(8..12)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
        .ok_or("truncated GLB: the 12-byte header is incomplete")?;
    if declared < 12 || declared as usize > bytes.len() {
        return Err(format!(
            "truncated or corrupt GLB: the header declares {declared} bytes, the file has {}",
            bytes.len()
        ));
    }
    Ok(())
}

/// Each buffer's bytes: the GLB binary chunk, a base64 data URI, or a file beside `path`.
fn load_buffers(gltf: &mut Gltf, path: &Path) -> Result<Vec<Vec<u8>>, SceneError> {
    let mut blob = gltf.blob.take();
    let mut out = Vec::new();
    for buffer in gltf.document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            Source::Bin => blob.take().ok_or_else(|| {
                SceneError::invalid(
                    path,
                    format!("buffer {i} has no uri and no GLB binary chunk"),
                )
            })?,
            Source::Uri(uri) => load_uri(uri, path)?,
        };
        if data.len() < buffer.length() {
            return Err(SceneError::invalid(
                path,
                format!(
                    "buffer {i} holds {} bytes, fewer than its byteLength {}",
                    data.len(),
                    buffer.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

fn load_uri(uri: &str, path: &Path) -> Result<Vec<u8>, SceneError> {
    if let Some(data) = uri.strip_prefix("data:") {
        let (_, encoded) = data
            .split_once(";base64,")
            .ok_or_else(|| SceneError::invalid(path, "a buffer's data URI is not base64"))?;
        return base64::decode(encoded)
            .ok_or_else(|| SceneError::invalid(path, "a buffer's data URI holds invalid base64"));
    }
    let file = path
        .parent()
        .unwrap_or(Path::new(""))
        .join(percent_decode(uri));
    std::fs::read(&file).map_err(|e| SceneError::io(file, e))
}

/// Relative URIs escape spaces and the like as `%XX`.
pub(super) fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match hex
            .filter(|_| b[i] == b'%')
            .map(|h| u8::from_str_radix(h, 16))
        {
            Some(Ok(byte)) => {
                out.push(byte);
                i += 3;
            }
            _ => {
                out.push(b[i]);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Every mesh of the default scene (else the first scene) with its node's world transform, in
/// depth-first order; with no scene at all, every mesh untransformed.
fn placed_meshes(doc: &Document) -> Result<Vec<(::gltf::Mesh<'_>, Mat4)>, String> {
    let Some(scene) = doc.default_scene().or_else(|| doc.scenes().next()) else {
        return Ok(doc.meshes().map(|m| (m, Mat4::IDENTITY)).collect());
    };
    let mut seen = vec![false; doc.nodes().len()];
    let mut stack: Vec<(Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    stack.reverse();
    let mut out = Vec::new();
    // A stack, not recursion: a deep chain of nodes in a bad file must not overflow ours.
    while let Some((node, world_from_parent)) = stack.pop() {
        let first_visit = seen
            .get_mut(node.index())
            .map(|s| !std::mem::replace(s, true));
        if first_visit != Some(true) {
            return Err(format!(
                "node {} is reached twice; the node hierarchy must be a tree",
                node.index()
            ));
        }
        let world = world_from_parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(m) = node.mesh() {
            out.push((m, world));
        }
        let children: Vec<Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(out)
}

/// What a face falls back to when its vertices carry no class or colour.
struct Fallback {
    class: Class,
    color: Option<[u8; 3]>,
}

impl Fallback {
    fn of(prim: &Primitive) -> Fallback {
        let material = prim.material();
        let class = material
            .name()
            .and_then(parse_class_label)
            .or_else(|| extras_class(prim.extras()))
            .or_else(|| extras_class(material.extras()))
            .unwrap_or(Class::VOID);
        // The default material (no index) is white by the spec but says nothing about colour.
        let color = material.index().map(|_| {
            let [r, g, b, _] = material.pbr_metallic_roughness().base_color_factor();
            [r, g, b].map(|c| srgb_from_linear(f64::from(c)))
        });
        Fallback { class, color }
    }
}

fn extras_class(extras: &::gltf::json::Extras) -> Option<Class> {
    let value: serde_json::Value = serde_json::from_str(extras.as_ref()?.get()).ok()?;
    Class::from_id(u32::try_from(value.get("mpcat40_class")?.as_u64()?).ok()?)
}

/// The per-vertex data of one primitive, labels checked and converted.
struct Vertices {
    positions: Vec<Vec3>,
    classes: Option<Vec<Class>>,
    instances: Option<Vec<u32>>,
    colors: Option<Vec<[u8; 3]>>,
}

impl Vertices {
    fn read(prim: &Primitive, buffers: &[Vec<u8>]) -> Result<Vertices, String> {
        let attr = |semantic, name, components: &[usize], count| {
            attribute(prim, buffers, semantic, name, components, count)
        };
        let positions =
            attr(Semantic::Positions, "POSITION", &[3], None)?.ok_or("no POSITION attribute")?;
        let n = Some(positions.count());
        let classes = attr(custom(CLASS_ATTRIBUTE), CLASS_ATTRIBUTE, &[1], n)?;
        let instances = attr(custom(INSTANCE_ATTRIBUTE), INSTANCE_ATTRIBUTE, &[1], n)?;
        let colors = attr(Semantic::Colors(0), "COLOR_0", &[3, 4], n)?;
        Ok(Vertices {
            positions: positions.elements().map(vec3).collect(),
            classes: convert(classes, CLASS_ATTRIBUTE, class_of)?,
            instances: convert(instances, INSTANCE_ATTRIBUTE, instance_of)?,
            colors: convert(colors, "COLOR_0", |c| {
                Ok([c[0], c[1], c[2]].map(srgb_from_linear))
            })?,
        })
    }
}

/// `gltf` names a custom attribute `_CLASS` as `Semantic::Extras("CLASS")`.
fn custom(name: &str) -> Semantic {
    Semantic::Extras(name.trim_start_matches('_').to_string())
}

/// An attribute's values if the primitive has it, checked for its element size and, given
/// `count`, for as many elements as POSITION has.
fn attribute(
    prim: &Primitive,
    buffers: &[Vec<u8>],
    semantic: Semantic,
    name: &str,
    components: &[usize],
    count: Option<usize>,
) -> Result<Option<Values>, String> {
    let Some(acc) = prim.get(&semantic) else {
        return Ok(None);
    };
    let values = accessor::read(&acc, buffers)?;
    if !components.contains(&values.components) {
        return Err(format!(
            "{name} has {} components per element; expected {components:?}",
            values.components
        ));
    }
    match count {
        Some(n) if n != values.count() => Err(format!(
            "{name} has {} elements but POSITION has {n}",
            values.count()
        )),
        _ => Ok(Some(values)),
    }
}

fn convert<T>(
    values: Option<Values>,
    name: &str,
    f: impl Fn(&[f64]) -> Result<T, String>,
) -> Result<Option<Vec<T>>, String> {
    values
        .map(|values| {
            values
                .elements()
                .enumerate()
                .map(|(i, e)| f(e).map_err(|m| format!("{name} element {i}: {m}")))
                .collect()
        })
        .transpose()
}

fn vec3(e: &[f64]) -> Vec3 {
    Vec3::new(e[0] as f32, e[1] as f32, e[2] as f32)
}

fn class_of(e: &[f64]) -> Result<Class, String> {
    let x = e[0];
    if x.fract() == 0.0 && (0.0..=40.0).contains(&x) {
        Ok(Class(x as u8))
    } else {
        Err(format!("{x} is not an mpcat40 class id (0..=40)"))
    }
}

fn instance_of(e: &[f64]) -> Result<u32, String> {
    let x = e[0];
    if x.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&x) {
        Ok(x as u32)
    } else {
        Err(format!("{x} is not an instance id (a whole number from 0)"))
    }
}

/// The vertex index of every face corner, three per face.
fn corners(prim: &Primitive, n: usize, buffers: &[Vec<u8>]) -> Result<Vec<usize>, String> {
    let corners: Vec<usize> = match prim.indices() {
        None => (0..n).collect(),
        Some(acc) => {
            let values = accessor::read(&acc, buffers)?;
            if values.components != 1 {
                return Err("indices are not SCALAR".into());
            }
            let index = |(i, x): (usize, &f64)| {
                (x.fract() == 0.0 && *x >= 0.0 && *x < n as f64)
                    .then_some(*x as usize)
                    .ok_or_else(|| format!("index {i} ({x}) is out of range ({n} vertices)"))
            };
            values
                .data
                .iter()
                .enumerate()
                .map(index)
                .collect::<Result<_, _>>()?
        }
    };
    Ok(corners)
}

fn read_primitive(
    prim: &Primitive,
    world_from_mesh: Mat4,
    buffers: &[Vec<u8>],
    mesh: &mut Mesh,
    textures: &mut Textures,
) -> Result<Read, String> {
    let mode = prim.mode();
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        return Ok(Read::Skipped(format!("{mode:?}").to_uppercase()));
    }
    let vertices = Vertices::read(prim, buffers)?;
    let corners = triangle_corners(mode, corners(prim, vertices.positions.len(), buffers)?)?;
    let fallback = Fallback::of(prim);
    let textured = textures.of(prim, buffers, vertices.positions.len())?;
    // A mirroring transform turns counter-clockwise faces clockwise; swap two corners back.
    let mirrored = world_from_mesh.determinant() < 0.0;
    let identity = world_from_mesh == Mat4::IDENTITY;
    // Skipping the identity keeps positions bit-exact: `-0.0 + 0.0` is `+0.0`.
    let place = |k: usize| {
        let p = vertices.positions[k];
        if identity {
            p
        } else {
            world_from_mesh.transform_point3(p)
        }
    };
    for face in corners.chunks_exact(3) {
        let mut v = [face[0], face[1], face[2]].map(place);
        let mut k = [face[0], face[1], face[2]];
        if mirrored {
            v.swap(1, 2);
            k.swap(1, 2);
        }
        mesh.triangles.push(label(v, face[0], &vertices, &fallback));
        textures
            .faces
            .push(textured.as_ref().map(|(texture, uv)| TexturedFace {
                texture: *texture,
                uv: k.map(|c| uv[c]),
            }));
    }
    Ok(Read::Triangles)
}

/// The corners of `mode`'s faces as a list of triangles (three corners each), wound as glTF
/// says: a strip's odd triangles swap their first two corners, a fan turns about its first
/// vertex. A degenerate strip or fan triangle (a repeated index) is kept: it has no area, and
/// no ray hits it.
fn triangle_corners(mode: Mode, corners: Vec<usize>) -> Result<Vec<usize>, String> {
    match mode {
        Mode::Triangles if corners.len().is_multiple_of(3) => Ok(corners),
        Mode::Triangles => Err(format!(
            "{} vertices do not make whole triangles",
            corners.len()
        )),
        Mode::TriangleStrip => Ok((2..corners.len())
            .flat_map(|i| {
                let (a, b, c) = (corners[i - 2], corners[i - 1], corners[i]);
                if i % 2 == 0 {
                    [a, b, c]
                } else {
                    [b, a, c]
                }
            })
            .collect()),
        Mode::TriangleFan => Ok((2..corners.len())
            .flat_map(|i| [corners[i - 1], corners[i], corners[0]])
            .collect()),
        other => Err(format!("mode {other:?} has no triangles")),
    }
}

/// A face labelled by its first corner `k`, with the fallbacks the module docs give.
fn label(v: [Vec3; 3], k: usize, vertices: &Vertices, fallback: &Fallback) -> Triangle {
    let class = vertices.classes.as_ref().map_or(fallback.class, |c| c[k]);
    let instance = vertices.instances.as_ref().map_or(0, |i| i[k]);
    let color = vertices
        .colors
        .as_ref()
        .map(|c| c[k])
        .or(fallback.color)
        .unwrap_or_else(|| class.color());
    Triangle {
        v,
        class,
        instance,
        color,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("my%20scene.bin"), "my scene.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("a%zzb"), "a%zzb");
    }

    #[test]
    fn glb_headers_that_lie_are_rejected() {
        assert!(check_glb_header(b"glTF\x02\0\0\0").is_err());
        assert!(check_glb_header(b"glTF\x02\0\0\0\x04\0\0\0").is_err());
        assert!(check_glb_header(b"glTF\x02\0\0\0\xff\0\0\0").is_err());
        assert!(check_glb_header(b"glTF\x02\0\0\0\x0c\0\0\0").is_ok());
    }
}
