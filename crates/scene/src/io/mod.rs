//! Mesh import and export: glTF/GLB, OBJ and PLY, keeping the per-face class, instance and
//! colour.
//!
//! Every format round-trips: exporting a mesh and importing the file gives back the same
//! triangles in the same order, with the same class, instance and colour on every face
//! (positions bit-exact; the text formats print the shortest decimal that parses back to the
//! same `f32`). Foreign files are read leniently: a class comes from whatever label the format
//! carries (an attribute, a material or group name, a face property) and falls back to void.
//!
//! Each exporter writes one vertex per face corner instead of sharing vertices: faces carry their
//! own colour and labels, and most formats only attach those to vertices.

mod base64;
mod gltf;
mod label;
pub mod mp3d;
mod obj;
mod ply;

use crate::{Mesh, SceneError};
use std::path::Path;

/// The mesh formats, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Glb,
    Gltf,
    Obj,
    Ply,
}

impl Format {
    fn of(path: &Path) -> Result<Format, SceneError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb") => Ok(Format::Glb),
            Some("gltf") => Ok(Format::Gltf),
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            _ => Err(SceneError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Reads a labelled mesh from a `.glb`, `.gltf`, `.obj` or `.ply` file, chosen by extension.
///
/// A file without triangles, or with a position that is not finite, is an error: no later stage
/// can use it.
pub fn import(path: &Path) -> Result<Mesh, SceneError> {
    import_with_warnings(path).map(|(mesh, _)| mesh)
}

/// [`import`], with what was left out of the file on the way: one line per kind (a glTF's
/// point and line primitives, which have no surface), for the caller to show.
pub fn import_with_warnings(path: &Path) -> Result<(Mesh, Vec<String>), SceneError> {
    import_textured(path).map(|i| (i.mesh, i.warnings))
}

/// What [`import_textured`] reads from a file.
#[derive(Debug)]
pub struct Imported {
    pub mesh: Mesh,
    /// What was left out (see [`import_with_warnings`]).
    pub warnings: Vec<String>,
    /// A glTF's base colour textures, when any face has one.
    pub textures: Option<crate::TextureSet>,
}

/// [`import_with_warnings`] with the base colour textures a glTF's faces sample.
pub fn import_textured(path: &Path) -> Result<Imported, SceneError> {
    let (mesh, warnings, textures) = match Format::of(path)? {
        Format::Glb | Format::Gltf => gltf::read(path)?,
        Format::Obj => (obj::read(path)?, Vec::new(), None),
        Format::Ply => {
            let (mesh, warnings) = semantic_ply(path)?;
            (mesh, warnings, None)
        }
    };
    check(&mesh, path)?;
    Ok(Imported {
        mesh,
        warnings,
        textures,
    })
}

/// A PLY; Habitat's `{scan}_semantic.ply` with its `{scan}.house` beside it takes its classes
/// from the house (see [`mp3d`]).
fn semantic_ply(path: &Path) -> Result<(Mesh, Vec<String>), SceneError> {
    let mut mesh = ply::read(path)?;
    let mut warnings = Vec::new();
    match mp3d::house_beside(path) {
        Some(house) if house.is_file() => mp3d::House::read(&house)?.label(&mut mesh),
        Some(house) => warnings.push(format!(
            "{}: no {} beside it, so its faces have no class (void)",
            path.display(),
            house.display()
        )),
        None => {}
    }
    Ok((mesh, warnings))
}

/// Writes a labelled mesh to a `.glb`, `.gltf`, `.obj` (with a `.mtl` beside it) or `.ply` file,
/// chosen by extension. Each file is written atomically (see [`crate::write_atomic`]).
///
/// ```
/// use glam::Vec3;
/// use sasra_scene::{io, Aabb, BoxFaces, Class, Mesh};
/// let mut mesh = Mesh::new();
/// let bed = Aabb::from_corners(Vec3::ZERO, Vec3::new(2.0, 0.5, 1.6));
/// mesh.push_box(&bed, BoxFaces::ALL, Class::BED, 3, [90, 60, 30]);
/// let path = std::env::temp_dir().join(format!("sasra-doc-{}.glb", std::process::id()));
/// io::export(&mesh, &path)?;
/// assert_eq!(io::import(&path)?, mesh);
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), sasra_scene::SceneError>(())
/// ```
pub fn export(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    let format = Format::of(path)?;
    check(mesh, path)?;
    match format {
        Format::Glb => gltf::write_glb(mesh, path),
        Format::Gltf => gltf::write_gltf(mesh, path),
        Format::Obj => obj::write(mesh, path),
        Format::Ply => ply::write(mesh, path),
    }
}

/// Rejects meshes that no format can hold faithfully and no later stage can use.
fn check(mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    if mesh.is_empty() {
        return Err(SceneError::invalid(path, "no triangles"));
    }
    for (i, t) in mesh.triangles.iter().enumerate() {
        if let Some(k) = t.v.iter().position(|p| !p.is_finite()) {
            return Err(SceneError::invalid(
                path,
                format!(
                    "triangle {i}, vertex {k}: position {} is not finite",
                    t.v[k]
                ),
            ));
        }
    }
    Ok(())
}

/// Splits `0..len` into maximal runs where `key` stays the same, so exporters can write a
/// group per run and still keep the face order.
fn runs<K: PartialEq>(len: usize, key: impl Fn(usize) -> K) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=len {
        if i == len || key(i) != key(start) {
            out.push(start..i);
            start = i;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_where_the_key_changes() {
        let keys = [1, 1, 2, 1, 1, 1];
        assert_eq!(runs(keys.len(), |i| keys[i]), vec![0..2, 2..3, 3..6]);
        assert!(runs(0, |i| i).is_empty());
    }

    #[test]
    fn format_is_chosen_by_extension() {
        assert_eq!(Format::of(Path::new("a/b.GLB")).ok(), Some(Format::Glb));
        assert!(matches!(
            Format::of(Path::new("a/b.stl")),
            Err(SceneError::UnsupportedFormat { .. })
        ));
    }
}
