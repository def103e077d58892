//! glTF 2.0, binary (`.glb`) or JSON with the buffer embedded as a base64 data URI (`.gltf`).
//!
//! What the writer puts in a file, and the reader takes back exactly:
//!
//! - one node and one mesh, and one primitive (mode TRIANGLES, not indexed) per run of
//!   consecutive faces of one class, so a mesh sorted by class gets one primitive per class and
//!   any other mesh still keeps its face order;
//! - a material per class present, named `"{id}_{name}"` (`"14_plant"`), double-sided, with the
//!   a white `baseColorFactor` (viewers multiply it with `COLOR_0`, so they show each face's own
//!   colour) and the class's palette colour in `extras.mpcat40_color`; the primitive's `extras` carry
//!   `{"mpcat40_class": 14, "mpcat40_name": "plant"}`;
//! - per vertex: `POSITION` (FLOAT VEC3, with min/max), `NORMAL` (FLOAT VEC3, flat per face),
//!   `COLOR_0` (FLOAT VEC3: the face colour, converted from sRGB to the linear colour glTF
//!   specifies; float so that sRGB -> linear -> sRGB gives back every byte), and the custom
//!   attributes `_CLASS` and `_INSTANCE` (FLOAT SCALAR, the face's class and instance ids).
//!   glTF forbids UNSIGNED_INT for custom attributes and the narrower integer types would need
//!   padding to four bytes each; a FLOAT holds every id up to 2^24 exactly, and the writer refuses
//!   larger instance ids rather than round them.
//!
//! The reader takes any glTF 2.0 file with TRIANGLES primitives, indexed or not, places each mesh
//! by its node's world transform in the default scene, and labels each face by its first vertex:
//! the class from `_CLASS`, else the material name (see [`super::label::parse_class_label`]),
//! else `extras.mpcat40_class` on the primitive or material, else void; the instance from
//! `_INSTANCE`, else 0; the colour from `COLOR_0`, else the material's `baseColorFactor`, else
//! the class palette colour.

mod accessor;
mod image;
mod read;
mod write;

pub(super) use read::read;
pub(super) use write::{write_glb, write_gltf};

/// The custom attribute that carries the mpcat40 class id of each vertex's face.
const CLASS_ATTRIBUTE: &str = "_CLASS";
/// The custom attribute that carries the instance id of each vertex's face.
const INSTANCE_ATTRIBUTE: &str = "_INSTANCE";
/// The largest id a FLOAT attribute holds exactly (every integer up to 2^24 is an `f32`).
const MAX_EXACT_ID: u32 = 1 << 24;

/// glTF colours are linear; ours are sRGB bytes.
pub(super) fn linear_from_srgb(c: u8) -> f32 {
    let s = f32::from(c) / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB byte nearest a linear colour component (clamped to 0..=1; NaN gives 0).
fn srgb_from_linear(l: f64) -> u8 {
    let l = l.clamp(0.0, 1.0);
    let s = if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_srgb_byte_survives_linear_floats() {
        for c in 0..=255u8 {
            assert_eq!(srgb_from_linear(f64::from(linear_from_srgb(c))), c);
        }
        assert_eq!(srgb_from_linear(f64::NAN), 0);
        assert_eq!(srgb_from_linear(2.0), 255);
    }
}
