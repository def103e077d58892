//! Reading OBJ, line by line, with the state the format carries between lines.

use crate::io::label::parse_class_label;
use crate::{Class, Mesh, SceneError, Triangle};
use glam::Vec3;
use std::collections::BTreeMap;
use std::path::Path;

pub(crate) fn read(path: &Path) -> Result<Mesh, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::io(path, e))?;
    // Lossy: a Latin-1 comment or name must not make the whole file unreadable.
    let text = String::from_utf8_lossy(&bytes);
    let mut reader = Reader::new(path.parent().unwrap_or(Path::new("")));
    for (i, line) in text.lines().enumerate() {
        reader
            .line(line)
            .map_err(|m| SceneError::syntax(path, i + 1, m))?;
    }
    Ok(reader.mesh)
}

/// What earlier lines have set: the vertices, and the current material, group and object.
struct Reader<'a> {
    dir: &'a Path,
    positions: Vec<Vec3>,
    colors: Vec<Option<[u8; 3]>>,
    /// `Kd` of each material in the `mtllib` files, as sRGB bytes.
    kd: BTreeMap<String, [u8; 3]>,
    material_class: Option<Class>,
    material_color: Option<[u8; 3]>,
    group_class: Option<Class>,
    instance: u32,
    mesh: Mesh,
}

impl<'a> Reader<'a> {
    fn new(dir: &'a Path) -> Reader<'a> {
        Reader {
            dir,
            positions: Vec::new(),
            colors: Vec::new(),
            kd: BTreeMap::new(),
            material_class: None,
            material_color: None,
            group_class: None,
            instance: 0,
            mesh: Mesh::new(),
        }
    }

    fn line(&mut self, line: &str) -> Result<(), String> {
        let line = line.split('#').next().unwrap_or_default();
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        let args: Vec<&str> = words.collect();
        match keyword {
            "v" => self.vertex(&args)?,
            "f" => self.face(&args)?,
            "usemtl" => self.use_material(&args.join(" ")),
            "g" => self.group_class = args.iter().find_map(|n| parse_class_label(n)),
            "o" => self.instance = instance_label(&args.join(" ")).unwrap_or(0),
            "mtllib" => self.load_materials(&args),
            // vt, vn, s, l, p, curves: nothing a labelled triangle needs.
            _ => {}
        }
        Ok(())
    }

    fn vertex(&mut self, args: &[&str]) -> Result<(), String> {
        let numbers = args
            .iter()
            .map(|s| {
                s.parse::<f32>()
                    .map_err(|_| format!("vertex coordinate {s:?} is not a number"))
            })
            .collect::<Result<Vec<f32>, String>>()?;
        let color = match numbers.len() {
            3 | 4 => None,
            6 | 7 => Some([numbers[3], numbers[4], numbers[5]].map(byte_from_unit)),
            n => {
                return Err(format!(
                    "vertex has {n} numbers; expected x y z [w] or x y z r g b"
                ))
            }
        };
        let p = Vec3::new(numbers[0], numbers[1], numbers[2]);
        if !p.is_finite() {
            return Err(format!(
                "vertex {}: position {p} is not finite",
                self.positions.len() + 1
            ));
        }
        self.positions.push(p);
        self.colors.push(color);
        Ok(())
    }

    fn face(&mut self, args: &[&str]) -> Result<(), String> {
        if args.len() < 3 {
            return Err(format!(
                "face has {} vertices; expected at least 3",
                args.len()
            ));
        }
        let corners = args
            .iter()
            .map(|a| self.index(a))
            .collect::<Result<Vec<usize>, String>>()?;
        let class = self.material_class.or(self.group_class).unwrap_or_default();
        let color = self.colors[corners[0]]
            .or(self.material_color)
            .unwrap_or_else(|| class.color());
        for k in 1..corners.len() - 1 {
            let v = [corners[0], corners[k], corners[k + 1]].map(|i| self.positions[i]);
            self.mesh.triangles.push(Triangle {
                v,
                class,
                instance: self.instance,
                color,
            });
        }
        Ok(())
    }

    /// The 0-based vertex a face corner (`v`, `v/vt`, `v//vn`, `v/vt/vn`) refers to; negative
    /// indices count back from the latest vertex.
    fn index(&self, corner: &str) -> Result<usize, String> {
        let first = corner.split('/').next().unwrap_or_default();
        let i: i64 = first
            .parse()
            .map_err(|_| format!("face corner {corner:?} does not start with a vertex index"))?;
        let n = self.positions.len() as i64;
        let k = if i < 0 { n + i } else { i - 1 };
        if i == 0 || k < 0 || k >= n {
            return Err(format!("face index {i} out of range ({n} vertices)"));
        }
        Ok(k as usize)
    }

    fn use_material(&mut self, name: &str) {
        self.material_class = parse_class_label(name);
        self.material_color = self.kd.get(name).copied();
    }

    /// Reads `Kd` from the named `.mtl` files; a missing or odd one only costs colours.
    fn load_materials(&mut self, names: &[&str]) {
        for name in names {
            if let Ok(bytes) = std::fs::read(self.dir.join(name)) {
                parse_mtl(&String::from_utf8_lossy(&bytes), &mut self.kd);
            }
        }
    }
}

fn parse_mtl(text: &str, kd: &mut BTreeMap<String, [u8; 3]>) {
    let mut current = None;
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["newmtl", name @ ..] => current = Some(name.join(" ")),
            ["Kd", r, g, b, ..] => {
                let rgb = [r, g, b].map(|s| s.parse::<f32>().ok().map(byte_from_unit));
                if let (Some(name), [Some(r), Some(g), Some(b)]) = (&current, rgb) {
                    kd.insert(name.clone(), [r, g, b]);
                }
            }
            _ => {}
        }
    }
}

/// `inst_12` or `instance_12` -> 12; any other object name carries no instance.
fn instance_label(name: &str) -> Option<u32> {
    let name = name.trim();
    let id = name
        .strip_prefix("inst_")
        .or_else(|| name.strip_prefix("instance_"))?;
    id.parse().ok()
}

fn byte_from_unit(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_labels() {
        assert_eq!(instance_label("inst_12"), Some(12));
        assert_eq!(instance_label("instance_0"), Some(0));
        assert_eq!(instance_label("Chair"), None);
        assert_eq!(instance_label("inst_-1"), None);
    }

    #[test]
    fn mtl_kd_is_read_per_material() {
        let mut kd = BTreeMap::new();
        parse_mtl(
            "newmtl a\nKd 1 0 0.5\nnewmtl b\nKd x 0 0\nnewmtl c\r\nKd 0 1 0\r\n",
            &mut kd,
        );
        assert_eq!(kd.get("a"), Some(&[255, 0, 128]));
        assert_eq!(kd.get("b"), None);
        assert_eq!(kd.get("c"), Some(&[0, 255, 0]));
    }
}
