//! Turning an episode's `scene_id` into a file path without letting a file escape the scenes
//! directory: episode files come from elsewhere, and a `scene_id` is a path they choose.

use std::path::{Component, Path, PathBuf};

use crate::error::DataError;

/// `scenes_dir` joined with `scene_id`, refusing ids that are absolute or contain `..`.
/// `.` components are dropped. Existence is not checked (see [`resolve_scene_existing`]).
///
/// ```
/// use std::path::Path;
/// let path = sasra_data::resolve_scene(Path::new("scenes"), "mp3d/a/./a.glb").unwrap();
/// assert_eq!(path, Path::new("scenes/mp3d/a/a.glb"));
/// assert!(sasra_data::resolve_scene(Path::new("scenes"), "../x").is_err());
/// ```
///
/// # Errors
/// [`DataError::Scene`] for an empty, absolute or climbing id.
pub fn resolve_scene(scenes_dir: &Path, scene_id: &str) -> Result<PathBuf, DataError> {
    let refuse = |problem: &str| DataError::Scene {
        scene_id: scene_id.to_owned(),
        problem: problem.to_owned(),
    };
    let mut path = scenes_dir.to_path_buf();
    for component in Path::new(scene_id).components() {
        match component {
            Component::Normal(part) => path.push(part),
            Component::CurDir => {}
            Component::ParentDir => return Err(refuse("contains `..`; expected a path inside the scenes directory, like mp3d/<scan>/<scan>.glb")),
            Component::RootDir | Component::Prefix(_) => return Err(refuse("is absolute; expected a path relative to the scenes directory, like mp3d/<scan>/<scan>.glb")),
        }
    }
    if path == scenes_dir {
        return Err(refuse(
            "names no file; expected a path like mp3d/<scan>/<scan>.glb",
        ));
    }
    Ok(path)
}

/// [`resolve_scene`], then checks that the file is there and, after following links, still
/// inside `scenes_dir`.
///
/// # Errors
/// [`DataError::Scene`] naming the missing file, or a link that leads out.
pub fn resolve_scene_existing(scenes_dir: &Path, scene_id: &str) -> Result<PathBuf, DataError> {
    let path = resolve_scene(scenes_dir, scene_id)?;
    let refuse = |problem: String| DataError::Scene {
        scene_id: scene_id.to_owned(),
        problem,
    };
    let real = path.canonicalize().map_err(|e| {
        refuse(format!(
            "scene file {} cannot be opened: {e}",
            path.display()
        ))
    })?;
    let root = scenes_dir.canonicalize().map_err(|e| {
        refuse(format!(
            "scenes directory {} cannot be opened: {e}",
            scenes_dir.display()
        ))
    })?;
    if !real.starts_with(&root) {
        return Err(refuse(format!(
            "{} links to {}, outside the scenes directory",
            path.display(),
            real.display()
        )));
    }
    if !real.is_file() {
        return Err(refuse(format!("{} is not a file", path.display())));
    }
    Ok(path)
}

/// The split file a user names: the file itself, or a split directory `.../{name}` holding
/// `{name}.json.gz` (as the benchmark writes them, `val_unseen/val_unseen.json.gz`).
///
/// # Errors
/// [`DataError::Split`] saying which of the two was expected.
pub fn resolve_split(split: &Path) -> Result<PathBuf, DataError> {
    let refuse = |problem: String| DataError::Split {
        path: split.to_path_buf(),
        problem,
    };
    if split.is_file() {
        return Ok(split.to_path_buf());
    }
    if split.is_dir() {
        if let Some(name) = split.file_name().and_then(|n| n.to_str()) {
            let f = split.join(format!("{name}.json.gz"));
            if f.is_file() {
                return Ok(f);
            }
            return Err(refuse(format!("no {name}.json.gz in this split directory")));
        }
    }
    Err(refuse("no such split file or directory".to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_is_its_file_or_the_directory_holding_its_namesake() {
        let dir = tempfile::tempdir().unwrap();
        let split = dir.path().join("val_seen");
        std::fs::create_dir(&split).unwrap();
        let err = resolve_split(&split).unwrap_err().to_string();
        assert!(
            err.contains("no val_seen.json.gz in this split directory"),
            "{err}"
        );
        let file = split.join("val_seen.json.gz");
        std::fs::write(&file, b"").unwrap();
        assert_eq!(resolve_split(&split).unwrap(), file);
        assert_eq!(resolve_split(&file).unwrap(), file);
        let missing = dir.path().join("nowhere");
        let err = resolve_split(&missing).unwrap_err().to_string();
        assert!(
            err.contains("nowhere: no such split file or directory"),
            "{err}"
        );
    }

    #[test]
    fn ids_that_climb_out_or_are_absolute_are_refused() {
        for id in ["../x", "/etc/passwd", "a/../../b", "a/../b", "", ".", "./"] {
            let err = resolve_scene(Path::new("scenes"), id).unwrap_err();
            assert!(err.to_string().contains(&format!("`{id}`")), "{id}: {err}");
        }
    }

    #[test]
    fn current_dir_components_are_dropped() {
        let path = resolve_scene(Path::new("scenes"), "a/./b").unwrap();
        assert_eq!(path, Path::new("scenes/a/b"));
        let real = "mp3d/zsNo4HB9uLZ/zsNo4HB9uLZ.glb";
        assert_eq!(
            resolve_scene(Path::new("/d"), real).unwrap(),
            Path::new("/d").join(real)
        );
    }

    #[test]
    fn existing_scene_is_found_and_missing_one_is_named() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("a")).unwrap();
        std::fs::write(dir.path().join("a/a.glb"), b"glb").unwrap();
        assert_eq!(
            resolve_scene_existing(dir.path(), "a/a.glb").unwrap(),
            dir.path().join("a/a.glb")
        );
        let err = resolve_scene_existing(dir.path(), "a/b.glb")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("b.glb") && err.contains("cannot be opened"),
            "{err}"
        );
        let err = resolve_scene_existing(dir.path(), "a")
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a file"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn link_out_of_the_scenes_dir_is_refused() {
        let outside = tempfile::tempdir().unwrap();
        std::fs::write(outside.path().join("secret"), b"x").unwrap();
        let dir = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink(outside.path().join("secret"), dir.path().join("s.glb"))
            .unwrap();
        let err = resolve_scene_existing(dir.path(), "s.glb")
            .unwrap_err()
            .to_string();
        assert!(err.contains("outside the scenes directory"), "{err}");
    }
}
