//! Reading a PLY body, ASCII or binary, element by element.

use super::header::{self, Element, Encoding, Kind, Scalar};
use crate::{Class, Mesh, SceneError, Triangle};
use glam::Vec3;
use std::path::Path;

pub(crate) fn read(path: &Path) -> Result<Mesh, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::io(path, e))?;
    let header = header::parse(&bytes).map_err(|(line, m)| SceneError::syntax(path, line, m))?;
    let body = &bytes[header.body..];
    let invalid = |m| SceneError::invalid(path, m);
    let mut source: Box<dyn Source> = match header.encoding {
        Encoding::Ascii => Box::new(Ascii::new(body).map_err(invalid)?),
        Encoding::Binary { big_endian } => Box::new(Binary {
            bytes: body,
            big_endian,
        }),
    };
    let mut data = Data::default();
    for element in &header.elements {
        match element.name.as_str() {
            "vertex" => data.read_vertices(element, source.as_mut()),
            "face" => data.read_faces(element, source.as_mut()),
            _ => read_element(element, source.as_mut(), None, |_, _, _| Ok(())),
        }
        .map_err(invalid)?;
    }
    data.mesh().map_err(invalid)
}

/// The next value of a given type in the body.
trait Source {
    fn value(&mut self, ty: Scalar) -> Result<f64, String>;
}

struct Binary<'a> {
    bytes: &'a [u8],
    big_endian: bool,
}

impl Source for Binary<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, String> {
        if self.bytes.len() < ty.size() {
            return Err("the file ends early".into());
        }
        let (head, rest) = self.bytes.split_at(ty.size());
        self.bytes = rest;
        Ok(decode(head, ty, self.big_endian))
    }
}

/// One value; `b` is exactly `ty.size()` bytes long.
fn decode(b: &[u8], ty: Scalar, big_endian: bool) -> f64 {
    fn le<const N: usize>(b: &[u8], big_endian: bool) -> [u8; N] {
        let mut a = [0; N];
        a.copy_from_slice(b);
        if big_endian {
            a.reverse();
        }
        a
    }
    match ty {
        Scalar::I8 => f64::from(b[0] as i8),
        Scalar::U8 => f64::from(b[0]),
        Scalar::I16 => f64::from(i16::from_le_bytes(le(b, big_endian))),
        Scalar::U16 => f64::from(u16::from_le_bytes(le(b, big_endian))),
        Scalar::I32 => f64::from(i32::from_le_bytes(le(b, big_endian))),
        Scalar::U32 => f64::from(u32::from_le_bytes(le(b, big_endian))),
        Scalar::F32 => f64::from(f32::from_le_bytes(le(b, big_endian))),
        Scalar::F64 => f64::from_le_bytes(le(b, big_endian)),
    }
}

struct Ascii<'a> {
    words: std::str::SplitAsciiWhitespace<'a>,
}

impl<'a> Ascii<'a> {
    fn new(body: &'a [u8]) -> Result<Ascii<'a>, String> {
        let text = std::str::from_utf8(body).map_err(|_| "the ASCII body is not text")?;
        Ok(Ascii {
            words: text.split_ascii_whitespace(),
        })
    }
}

impl Source for Ascii<'_> {
    fn value(&mut self, _: Scalar) -> Result<f64, String> {
        let word = self.words.next().ok_or("the file ends early")?;
        word.parse()
            .map_err(|_| format!("{word:?} is not a number"))
    }
}

/// Reads every record of `element`, handing `each` the record's index, its scalar values (by
/// property index; lists read as 0) and the items of the list property `keep`.
fn read_element(
    element: &Element,
    source: &mut dyn Source,
    keep: Option<usize>,
    mut each: impl FnMut(usize, &[f64], &[f64]) -> Result<(), String>,
) -> Result<(), String> {
    if element.properties.is_empty() {
        // Empty records take no bytes; a huge count must not spin here.
        return Ok(());
    }
    let mut scalars = vec![0.0; element.properties.len()];
    let mut items = Vec::new();
    for i in 0..element.count {
        items.clear();
        for (p, property) in element.properties.iter().enumerate() {
            let list = (keep == Some(p)).then_some(&mut items);
            read_property(property.kind, source, &mut scalars[p], list)
                .map_err(|m| format!("{} {i}, property {}: {m}", element.name, property.name))?;
        }
        each(i, &scalars, &items)?;
    }
    Ok(())
}

fn read_property(
    kind: Kind,
    source: &mut dyn Source,
    scalar: &mut f64,
    mut list: Option<&mut Vec<f64>>,
) -> Result<(), String> {
    match kind {
        Kind::Scalar(ty) => *scalar = source.value(ty)?,
        Kind::List { count, item } => {
            let n = source.value(count)?;
            if !(n >= 0.0 && n.fract() == 0.0) {
                return Err(format!("list length {n} is not a count"));
            }
            for _ in 0..n as u64 {
                let v = source.value(item)?;
                if let Some(list) = list.as_mut() {
                    list.push(v);
                }
            }
        }
    }
    Ok(())
}

/// One face as read, before its vertex indices are checked.
struct Face {
    /// Where its corners start in [`Data::corners`], and how many it has.
    first: usize,
    len: usize,
    instance: Option<u32>,
    class: Class,
    color: Option<[u8; 3]>,
}

#[derive(Default)]
struct Data {
    positions: Vec<Vec3>,
    colors: Option<Vec<[u8; 3]>>,
    instances: Option<Vec<u32>>,
    corners: Vec<f64>,
    faces: Vec<Face>,
}

/// Where a colour's three channels are, and whether they are floats (0..1) or bytes.
type ColorProperties = Option<([usize; 3], bool)>;

fn color_properties(element: &Element) -> ColorProperties {
    let channel = |names: &[&str]| element.scalar(names);
    match (
        channel(&["red", "r", "diffuse_red"]),
        channel(&["green", "g", "diffuse_green"]),
        channel(&["blue", "b", "diffuse_blue"]),
    ) {
        (Some((r, ty)), Some((g, _)), Some((b, _))) => Some(([r, g, b], ty.is_float())),
        _ => None,
    }
}

fn color(values: &[f64], at: ColorProperties) -> Option<[u8; 3]> {
    let (channels, float) = at?;
    let scale = if float { 255.0 } else { 1.0 };
    Some(channels.map(|c| (values[c] * scale).round().clamp(0.0, 255.0) as u8))
}

/// Ids are whole numbers from 0; a negative id (MP3D's -1) means no instance.
fn instance(x: f64) -> u32 {
    if x > 0.0 {
        x as u32
    } else {
        0
    }
}

impl Data {
    fn read_vertices(&mut self, element: &Element, source: &mut dyn Source) -> Result<(), String> {
        if !self.positions.is_empty() {
            return Err("more than one vertex element".into());
        }
        let axis = |name: &str| {
            element
                .scalar(&[name])
                .map(|(i, _)| i)
                .ok_or_else(|| format!("element vertex has no scalar property {name}"))
        };
        let xyz = [axis("x")?, axis("y")?, axis("z")?];
        let rgb = color_properties(element);
        let object = element.scalar(&["objectId", "object_id"]).map(|(i, _)| i);
        let mut colors = Vec::new();
        let mut instances = Vec::new();
        read_element(element, source, None, |i, values, _| {
            let p = Vec3::from_array(xyz.map(|k| values[k] as f32));
            if !p.is_finite() {
                return Err(format!("vertex {i}: position {p} is not finite"));
            }
            self.positions.push(p);
            colors.extend(color(values, rgb));
            instances.extend(object.map(|k| instance(values[k])));
            Ok(())
        })?;
        self.colors = rgb.map(|_| colors);
        self.instances = object.map(|_| instances);
        Ok(())
    }

    fn read_faces(&mut self, element: &Element, source: &mut dyn Source) -> Result<(), String> {
        let indices = element
            .list(&["vertex_indices", "vertex_index"])
            .ok_or("element face has no list property vertex_indices")?;
        let object = element.scalar(&["object_id", "objectId", "instance_id"]);
        let category = element.scalar(&["category_id", "class", "class_id"]);
        let rgb = color_properties(element);
        read_element(element, source, Some(indices), |_, values, corners| {
            self.faces.push(Face {
                first: self.corners.len(),
                len: corners.len(),
                instance: object.map(|(k, _)| instance(values[k])),
                class: category.map_or(Class::VOID, |(k, _)| mpcat40(values[k])),
                color: color(values, rgb),
            });
            self.corners.extend_from_slice(corners);
            Ok(())
        })
    }

    /// The faces as triangles, fan-triangulated, every vertex index checked.
    fn mesh(&self) -> Result<Mesh, String> {
        let mut mesh = Mesh::new();
        for (f, face) in self.faces.iter().enumerate() {
            if face.len < 3 {
                return Err(format!(
                    "face {f} has {} vertices; expected at least 3",
                    face.len
                ));
            }
            let corners = self.corners[face.first..face.first + face.len]
                .iter()
                .map(|x| {
                    self.vertex(*x).ok_or_else(|| {
                        format!(
                            "face {f}: vertex index {x} out of range ({} vertices)",
                            self.positions.len()
                        )
                    })
                })
                .collect::<Result<Vec<usize>, String>>()?;
            let first = corners[0];
            let instance = face
                .instance
                .or_else(|| self.instances.as_ref().map(|i| i[first]))
                .unwrap_or(0);
            let color = face
                .color
                .or_else(|| self.colors.as_ref().map(|c| c[first]))
                .unwrap_or_else(|| face.class.color());
            for k in 1..corners.len() - 1 {
                mesh.triangles.push(Triangle {
                    v: [first, corners[k], corners[k + 1]].map(|i| self.positions[i]),
                    class: face.class,
                    instance,
                    color,
                });
            }
        }
        Ok(mesh)
    }

    fn vertex(&self, x: f64) -> Option<usize> {
        (x.fract() == 0.0 && x >= 0.0 && x < self.positions.len() as f64).then_some(x as usize)
    }
}

/// A `category_id` as an mpcat40 class; anything that is not an id 0..=40 is void.
fn mpcat40(x: f64) -> Class {
    if x.fract() == 0.0 && (0.0..=40.0).contains(&x) {
        Class(x as u8)
    } else {
        Class::VOID
    }
}
