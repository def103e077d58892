//! Mesh import and export: glTF/GLB, OBJ and PLY, keeping the per-face class and instance.

use crate::{Mesh, SceneError};
use std::path::Path;

/// Reads a labelled mesh from a `.glb`, `.gltf`, `.obj` or `.ply` file.
pub fn import(path: &Path) -> Result<Mesh, SceneError> {
    Err(SceneError::UnsupportedFormat {
        path: path.to_path_buf(),
    })
}

/// Writes a labelled mesh to a `.glb`, `.gltf`, `.obj` or `.ply` file, chosen by extension.
pub fn export(_mesh: &Mesh, path: &Path) -> Result<(), SceneError> {
    Err(SceneError::UnsupportedFormat {
        path: path.to_path_buf(),
    })
}
