//! Reading accessors with every range checked first: a bad file must give an error, and the
//! `gltf` crate's own reader slices buffers without checking.

use gltf::accessor::{DataType, Dimensions};
use gltf::Accessor;

/// The elements of one accessor as `f64` (which holds every component type exactly), flat,
/// `components` values per element, normalised integers already mapped as glTF defines.
#[derive(Debug)]
pub(super) struct Values {
    pub data: Vec<f64>,
    pub components: usize,
}

impl Values {
    pub fn elements(&self) -> std::slice::ChunksExact<'_, f64> {
        self.data.chunks_exact(self.components)
    }

    pub fn count(&self) -> usize {
        self.data.len() / self.components
    }
}

pub(super) fn read(acc: &Accessor, buffers: &[Vec<u8>]) -> Result<Values, String> {
    let i = acc.index();
    if acc.sparse().is_some() {
        return Err(format!("accessor {i} is sparse, which is not supported"));
    }
    let components = components(acc.dimensions())
        .ok_or_else(|| format!("accessor {i} is a matrix, not vertex data"))?;
    let size = acc.data_type().size();
    let (bytes, stride) = span(acc, components * size, buffers)?;
    let mut data = Vec::with_capacity(acc.count() * components);
    for k in 0..acc.count() {
        let element = &bytes[k * stride..][..components * size];
        for c in element.chunks_exact(size) {
            data.push(component(c, acc.data_type(), acc.normalized()));
        }
    }
    Ok(Values { data, components })
}

fn components(d: Dimensions) -> Option<usize> {
    match d {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4 => None,
    }
}

/// The bytes from the accessor's first element to the end of its buffer view, once checked to
/// hold all `count` elements of `element` bytes, and the stride between elements.
fn span<'b>(
    acc: &Accessor,
    element: usize,
    buffers: &'b [Vec<u8>],
) -> Result<(&'b [u8], usize), String> {
    let i = acc.index();
    let view = acc
        .view()
        .ok_or_else(|| format!("accessor {i} has no bufferView"))?;
    let (v, b) = (view.index(), view.buffer().index());
    let buffer = buffers
        .get(b)
        .ok_or_else(|| format!("buffer view {v} refers to missing buffer {b}"))?;
    let view_bytes = view
        .offset()
        .checked_add(view.length())
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| {
            format!(
                "buffer view {v} (bytes {}..{}) runs past the end of buffer {b} ({} bytes)",
                view.offset(),
                view.offset().saturating_add(view.length()),
                buffer.len()
            )
        })?;
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "buffer view {v} has byteStride {stride}, less than accessor {i}'s {element}-byte elements"
        ));
    }
    if acc.count() == 0 {
        return Ok((&[], stride));
    }
    let needed = (acc.count() - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(element))
        .and_then(|n| n.checked_add(acc.offset()));
    match needed {
        Some(n) if n <= view_bytes.len() => Ok((&view_bytes[acc.offset()..], stride)),
        _ => Err(format!(
            "accessor {i} ({} elements of {element} bytes every {stride}, from byte {}) runs past \
             the end of buffer view {v} ({} bytes)",
            acc.count(),
            acc.offset(),
            view_bytes.len()
        )),
    }
}

/// One little-endian component; `b` is exactly `ty.size()` bytes long.
fn component(b: &[u8], ty: DataType, normalized: bool) -> f64 {
    let raw = match ty {
        DataType::I8 => f64::from(b[0] as i8),
        DataType::U8 => f64::from(b[0]),
        DataType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        DataType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        DataType::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DataType::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    };
    match (ty, normalized) {
        (DataType::I8, true) => (raw / 127.0).max(-1.0),
        (DataType::U8, true) => raw / 255.0,
        (DataType::I16, true) => (raw / 32767.0).max(-1.0),
        (DataType::U16, true) => raw / 65535.0,
        _ => raw,
    }
}
