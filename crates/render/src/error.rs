use std::path::PathBuf;

/// Why a camera was refused or an image could not be written; each variant names the field
/// or the file.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("camera {field} is {value}; expected {expected}")]
    Camera {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("cannot write {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot encode PNG {}", path.display())]
    Png {
        path: PathBuf,
        #[source]
        source: png::EncodingError,
    },
    #[error(
        "cannot write {}: instance id {instance} does not fit a 16-bit PNG",
        path.display()
    )]
    InstanceTooLarge { path: PathBuf, instance: u32 },
    #[error(
        "image for {} has {len} pixels but is said to be {width} x {height}",
        path.display()
    )]
    ImageSize {
        path: PathBuf,
        width: u32,
        height: u32,
        len: usize,
    },
}
