use std::path::PathBuf;

/// Why a scene could not be read or written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read or write {path}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    /// An OBJ file or a PLY header that does not parse, at a 1-based line.
    #[error("{path}:{line}: {message}")]
    Syntax {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error(
        "{path}: unsupported scene format; meshes end in .glb, .gltf, .obj or .ply, and a \
         generated house is its directory or its house.json"
    )]
    UnsupportedFormat { path: PathBuf },
}

impl SceneError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> SceneError {
        SceneError::Io {
            path: path.into(),
            source,
        }
    }

    pub fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            path: path.into(),
            message: message.into(),
        }
    }

    pub fn syntax(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> SceneError {
        SceneError::Syntax {
            path: path.into(),
            line,
            message: message.into(),
        }
    }
}
