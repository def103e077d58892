//! A scene as every later stage sees it: a labelled mesh, and the house layout when the scene
//! is a procedural house.

use crate::{House, Mesh, SceneError, UpAxis};
use std::path::{Path, PathBuf};

/// The file inside a house directory that holds the layout.
pub const HOUSE_FILE: &str = "house.json";

/// A labelled mesh, with its house layout when it was generated here.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (a house directory or a mesh file), for messages.
    pub source: PathBuf,
    pub mesh: Mesh,
    pub house: Option<House>,
    /// What loading left out of the file (see [`crate::io::import_with_warnings`]), for the
    /// caller to show; empty for a house.
    pub warnings: Vec<String>,
    /// The base colour textures the mesh's faces sample, when a glTF has them.
    pub textures: Option<std::sync::Arc<crate::TextureSet>>,
    /// The mesh the semantic sensor sees when it is not `mesh`: a Matterport scan's
    /// `{scan}_semantic.ply`, classed by its `.house` (Habitat renders colour and depth from the
    /// stage and semantics from this mesh).
    pub semantic: Option<Mesh>,
}

impl Scene {
    /// A scene made from a generated house.
    pub fn from_house(house: House, source: impl Into<PathBuf>) -> Scene {
        Scene {
            source: source.into(),
            mesh: house.mesh(),
            house: Some(house),
            warnings: Vec::new(),
            textures: None,
            semantic: None,
        }
    }

    /// Reads a house directory, a `house.json`, or a mesh file (`.glb`, `.gltf`, `.obj`, `.ply`)
    /// whose up axis is +y.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        Scene::load_with_up(path, UpAxis::Y)
    }

    /// [`Scene::load`] for a mesh file whose up axis is `up`, turned into the y-up frame (a
    /// house is always y up; any other `up` for one is an error).
    pub fn load_with_up(path: &Path, up: UpAxis) -> Result<Scene, SceneError> {
        let house_up = |scene: Result<Scene, SceneError>| {
            if up != UpAxis::Y {
                return Err(SceneError::invalid(
                    path,
                    "a generated house is y up; an up axis applies to mesh files only",
                ));
            }
            scene
        };
        if path.is_dir() {
            return house_up(Scene::load_house(&path.join(HOUSE_FILE), path));
        }
        if !path.exists() {
            return Err(SceneError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or directory"),
            ));
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("json") => house_up(Scene::load_house(path, path)),
            Some("glb") | Some("gltf") | Some("obj") | Some("ply") => {
                let imported = crate::io::import_textured(path)?;
                Ok(Scene {
                    source: path.to_path_buf(),
                    mesh: imported.mesh.with_up(up),
                    house: None,
                    warnings: imported.warnings,
                    textures: imported.textures.map(std::sync::Arc::new),
                    semantic: None,
                })
            }
            _ => Err(SceneError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// A scene file of a dataset (an episode's `scene_id` resolved under `--scenes`), read with
    /// habitat-sim's default frame for its name: a `.glb` or `.gltf` stage is Matterport's,
    /// z up (Habitat's stage default, gravity -z), turned to y up; a generated house and any
    /// other mesh file are y up. For a Matterport scan (`{scan}.glb` with `{scan}_semantic.ply`
    /// and `{scan}.house` beside it) the glb gives colour (its textures) and depth, and the
    /// semantic PLY, classed by the house, gives [`Scene::semantic`], as in Habitat.
    ///
    /// # Errors
    /// As [`Scene::load`].
    pub fn load_dataset(path: &Path) -> Result<Scene, SceneError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("glb") | Some("gltf")) || path.is_dir() {
            return Scene::load(path);
        }
        let semantic = path.file_stem().and_then(|s| s.to_str()).map(|stem| {
            // HM3D names its stage `{scene}.basis.glb`; Matterport's is `{scan}.glb`.
            path.with_file_name(format!("{stem}_semantic.ply"))
        });
        let mut scene = Scene::load_with_up(path, UpAxis::Z)?;
        if let Some(ply) = semantic.filter(|p| p.is_file()) {
            if crate::io::mp3d::house_beside(&ply).is_some_and(|h| h.is_file()) {
                let classes = Scene::load_with_up(&ply, UpAxis::Z)?;
                scene.warnings.extend(classes.warnings);
                scene.semantic = Some(classes.mesh);
            }
        }
        Ok(scene)
    }

    fn load_house(file: &Path, source: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(file).map_err(|e| SceneError::io(file, e))?;
        let house: House = serde_json::from_str(&text)
            .map_err(|e| SceneError::invalid(file, format!("not a valid house file: {e}")))?;
        Ok(Scene::from_house(house, source))
    }
}

/// Writes a house into `dir` (created if needed) as `house.json`, atomically: the file is
/// written beside its final name and renamed over it, so a killed process leaves either the old
/// file or the new one.
pub fn save_house(house: &House, dir: &Path) -> Result<PathBuf, SceneError> {
    std::fs::create_dir_all(dir).map_err(|e| SceneError::io(dir, e))?;
    let path = dir.join(HOUSE_FILE);
    let text = serde_json::to_string(house)
        .map_err(|e| SceneError::invalid(&path, format!("cannot serialise house: {e}")))?;
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// Writes `bytes` to `path` through a temporary file in the same directory (`{name}.tmp`),
/// synced, and a rename: a killed process leaves the old file or the new one. A write that
/// fails (a full disk) removes the temporary file before reporting it, giving its space back.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        std::io::Write::write_all(&mut f, bytes)?;
        f.sync_all()
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(SceneError::io(&tmp, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| SceneError::io(path, e))
}
