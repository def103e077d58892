//! Matterport3D's semantics as Habitat ships them: `{scan}_semantic.ply`, whose faces carry only
//! an `int object_id`, and `{scan}.house`, the ASCII file that says what each object is.
//!
//! `.house` (Matterport's `data_organization.md`; read as habitat-sim's `Mp3dSemanticScene`
//! does): first line `ASCII 1.1`, then one record per line, fields separated by spaces. The
//! reader uses
//!
//! ```text
//! L level_index #regions label  px py pz  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
//! R region_index level_index 0 0 label  px py pz  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
//! C category_index label_id label_name mpcat40_id mpcat40_name 0 0 0 0 0
//! O object_index region_index category_index px py pz  a0x a0y a0z  a1x a1y a1z  r0 r1 r2 0 0 0 0 0 0 0 0
//! ```
//!
//! and skips every other record (H, P, S, V, I, E). A face's class is then Habitat's:
//! `C[O[object_id].category_index].mpcat40_id`, void where the object has no category
//! (`category_index < 0`), where the id is 41 (`unlabeled`, outside sasra's 0..=40), or where the
//! face has no object (`object_id < 0`). Its region's label (a letter: `b` bedroom, `k`
//! kitchen, ..., `-` none) is kept per object for room types.

use crate::{Class, Mesh, SceneError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The header line every `.house` starts with.
pub const HOUSE_HEADER: &str = "ASCII 1.1";
/// mpcat40's `unlabeled`, which sasra reads as void.
pub const MPCAT40_UNLABELED: i64 = 41;

/// One `C` record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Category {
    /// Matterport's raw category id (`label_id`).
    pub label_id: i64,
    /// Its name, `#` read as a space.
    pub label_name: String,
    /// The mpcat40 index (0..=41).
    pub mpcat40_id: i64,
    pub mpcat40_name: String,
}

/// One `O` record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Object {
    /// Index into the regions; negative for none.
    pub region: i64,
    /// Index into the categories; negative for none.
    pub category: i64,
}

/// One `R` record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub level: i64,
    /// Matterport's region label: `a` bathroom, `b` bedroom, ..., `-` no label.
    pub label: char,
}

/// What a `.house` says about a scan's objects.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct House {
    pub categories: BTreeMap<i64, Category>,
    pub objects: BTreeMap<i64, Object>,
    pub regions: BTreeMap<i64, Region>,
    /// Level indices that have an `L` record.
    pub levels: Vec<i64>,
}

impl House {
    /// Reads `path`.
    ///
    /// # Errors
    /// [`SceneError::Syntax`] naming the line and the field that is wrong, or the header.
    pub fn read(path: &Path) -> Result<House, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::io(path, e))?;
        House::parse(&text).map_err(|(line, message)| SceneError::syntax(path, line, message))
    }

    /// Parses the text of a `.house`; an error is `(1-based line, message)`.
    pub fn parse(text: &str) -> Result<House, (usize, String)> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, first)) if first.trim() == HOUSE_HEADER => {}
            _ => {
                return Err((
                    1,
                    format!(
                        "not a Matterport .house file: expected the first line {HOUSE_HEADER:?}"
                    ),
                ))
            }
        }
        let mut house = House::default();
        for (i, line) in lines {
            let n = i + 1;
            let f: Vec<&str> = line.split_whitespace().collect();
            let Some(&kind) = f.first() else { continue };
            let int = |k: usize, what: &str| -> Result<i64, (usize, String)> {
                let v = f.get(k).ok_or_else(|| {
                    (
                        n,
                        format!("{kind} record: no field {k} ({what}); the line ends early"),
                    )
                })?;
                v.parse::<i64>()
                    .map_err(|_| (n, format!("{kind} record: {what} {v:?} is not an integer")))
            };
            let text = |k: usize, what: &str| -> Result<String, (usize, String)> {
                f.get(k)
                    .map(|s| s.replace('#', " "))
                    .ok_or_else(|| (n, format!("{kind} record: no field {k} ({what})")))
            };
            match kind {
                "C" => {
                    let index = int(1, "category_index")?;
                    let mpcat40_id = int(4, "mpcat40_id")?;
                    if !(0..=MPCAT40_UNLABELED).contains(&mpcat40_id) {
                        return Err((
                            n,
                            format!("C record: mpcat40_id {mpcat40_id} is not an mpcat40 index (0..=41)"),
                        ));
                    }
                    let c = Category {
                        label_id: int(2, "label_id")?,
                        label_name: text(3, "label_name")?,
                        mpcat40_id,
                        mpcat40_name: text(5, "mpcat40_name")?,
                    };
                    insert(&mut house.categories, index, c, n, "category")?;
                }
                "O" => {
                    let index = int(1, "object_index")?;
                    let o = Object {
                        region: int(2, "region_index")?,
                        category: int(3, "category_index")?,
                    };
                    insert(&mut house.objects, index, o, n, "object")?;
                }
                "R" => {
                    let index = int(1, "region_index")?;
                    let label = text(5, "label")?;
                    let mut chars = label.chars();
                    let (Some(label), None) = (chars.next(), chars.next()) else {
                        return Err((n, format!("R record: label {label:?} is not one letter")));
                    };
                    let r = Region {
                        level: int(2, "level_index")?,
                        label,
                    };
                    insert(&mut house.regions, index, r, n, "region")?;
                }
                "L" => house.levels.push(int(1, "level_index")?),
                _ => {}
            }
        }
        Ok(house)
    }

    /// The class of the faces of object `object_id` (negative: no object), Habitat's rule.
    pub fn class_of(&self, object_id: i64) -> Class {
        self.objects
            .get(&object_id)
            .and_then(|o| self.categories.get(&o.category))
            .and_then(|c| u32::try_from(c.mpcat40_id).ok())
            .and_then(Class::from_id)
            .unwrap_or(Class::VOID)
    }

    /// The label of object `object_id`'s region, `None` where it has none.
    pub fn region_label_of(&self, object_id: i64) -> Option<char> {
        let o = self.objects.get(&object_id)?;
        self.regions
            .get(&o.region)
            .map(|r| r.label)
            .filter(|&l| l != '-')
    }

    /// Gives every face of `mesh` the class of its object (its instance id is the object id
    /// Habitat's semantic PLY stores), and the instances Habitat gives them.
    pub fn label(&self, mesh: &mut Mesh) {
        for t in &mut mesh.triangles {
            t.class = self.class_of(i64::from(t.instance));
        }
    }

    /// A `.house` for `mesh` whose objects are its instances: one category per class present
    /// (its mpcat40 id and name), one object per instance with the class of its first face,
    /// one level and one unlabelled region. Written in the record layout above, so that
    /// [`House::read`] and Habitat's parser read it; the boxes and counts it has no use for are
    /// zeros.
    pub fn text_for(mesh: &Mesh) -> String {
        let mut classes: BTreeMap<u8, ()> = BTreeMap::new();
        let mut objects: BTreeMap<u32, Class> = BTreeMap::new();
        for t in &mesh.triangles {
            classes.insert(t.class.0, ());
            objects.entry(t.instance).or_insert(t.class);
        }
        let category_index: BTreeMap<u8, usize> =
            classes.keys().enumerate().map(|(i, &c)| (c, i)).collect();
        let mut out = format!("{HOUSE_HEADER}\n");
        out += &format!(
            "H sasra generated 0 0 0 0 0 {} {} 1 0 1  0 0 0 0 0  0 0 0 0 0 0  0 0 0 0 0\n",
            objects.len(),
            classes.len()
        );
        out += "L 0 1 - 0 0 0  0 0 0 0 0 0  0 0 0 0 0\n";
        out += "R 0 0 0 0 -  0 0 0  0 0 0 0 0 0  0 0 0 0 0\n";
        for (&c, &i) in &category_index {
            let name = Class(c).name();
            out += &format!(
                "C {i} {c} {} {c} {name} 0 0 0 0 0\n",
                name.replace(' ', "#")
            );
        }
        for (&instance, class) in &objects {
            out += &format!(
                "O {instance} 0 {} 0 0 0  1 0 0  0 1 0  0 0 0 0 0 0 0 0 0 0 0\n",
                category_index[&class.0]
            );
        }
        out
    }
}

fn insert<T>(
    map: &mut BTreeMap<i64, T>,
    index: i64,
    value: T,
    line: usize,
    what: &str,
) -> Result<(), (usize, String)> {
    if map.insert(index, value).is_some() {
        return Err((line, format!("{what} {index} is defined twice")));
    }
    Ok(())
}

/// `{scan}.house` beside `{scan}_semantic.ply`, if `path` is named like Habitat's semantic mesh.
pub fn house_beside(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_str()?;
    let scan = name.strip_suffix("_semantic.ply")?;
    Some(path.with_file_name(format!("{scan}.house")))
}

/// Writes `mesh` as Habitat's `{scan}_semantic.ply` (faces with `int object_id` only, no
/// class: the objects of [`as_objects`]) and `{scan}.house` beside it.
///
/// # Errors
/// The file that could not be written, or a mesh PLY cannot hold.
pub fn write_semantic(mesh: &Mesh, ply: &Path) -> Result<(), SceneError> {
    let house = house_beside(ply)
        .ok_or_else(|| SceneError::invalid(ply, "a semantic mesh is named {scan}_semantic.ply"))?;
    let objects = as_objects(mesh);
    super::ply::write_object_ids(&objects, ply)?;
    crate::write_atomic(&house, House::text_for(&objects).as_bytes())
}

/// `mesh` with one instance per (instance, class) pair, numbered from 0 in that order: a
/// Matterport object has one category, and a generated object may hold two classes (a plant's
/// pot is `objects`).
pub fn as_objects(mesh: &Mesh) -> Mesh {
    let pairs: BTreeMap<(u32, u8), u32> = mesh
        .triangles
        .iter()
        .map(|t| (t.instance, t.class.0))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .zip(0..)
        .collect();
    let mut out = mesh.clone();
    for t in &mut out.triangles {
        t.instance = pairs[&(t.instance, t.class.0)];
    }
    out
}
