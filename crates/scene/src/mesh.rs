//! Triangle meshes with a semantic class, an instance id and a colour on every face: the one
//! representation that procedural houses and imported meshes share, so one renderer and one
//! navigation builder serve both.

use crate::{Aabb, Class};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// One labelled triangle. Vertices are counter-clockwise seen from the front (the side the
/// normal points to); the renderer draws both sides.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Triangle {
    pub v: [Vec3; 3],
    pub class: Class,
    /// Object instance id (0 = none); unique per object within a scene.
    pub instance: u32,
    /// Base colour (sRGB) before shading.
    pub color: [u8; 3],
}

impl Triangle {
    /// The unnormalised normal `(v1 - v0) x (v2 - v0)`; its length is twice the area.
    pub fn normal(&self) -> Vec3 {
        (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0])
    }

    pub fn aabb(&self) -> Aabb {
        let mut b = Aabb::empty();
        self.v.iter().for_each(|p| b.grow(*p));
        b
    }
}

/// A labelled triangle soup.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    pub triangles: Vec<Triangle>,
}

/// Which axis of a mesh file points up. Everything here is y up (Habitat's frame); raw
/// Matterport meshes, and Habitat's MP3D scenes before its dataset config turns them, are z up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpAxis {
    #[default]
    #[serde(rename = "y")]
    Y,
    #[serde(rename = "z")]
    Z,
}

impl UpAxis {
    /// `point` of a mesh with this up axis in the y-up frame: for z up, `(x, y, z) -> (x, z, -y)`,
    /// a rotation (so windings, and which side a face faces, are kept).
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_scene::UpAxis;
    /// assert_eq!(UpAxis::Z.to_y_up(Vec3::new(1.0, 2.0, 3.0)), Vec3::new(1.0, 3.0, -2.0));
    /// assert_eq!(UpAxis::Y.to_y_up(Vec3::new(1.0, 2.0, 3.0)), Vec3::new(1.0, 2.0, 3.0));
    /// ```
    pub fn to_y_up(self, point: Vec3) -> Vec3 {
        match self {
            UpAxis::Y => point,
            UpAxis::Z => Vec3::new(point.x, point.z, -point.y),
        }
    }

    /// The inverse of [`UpAxis::to_y_up`]: a y-up point in this axis' frame (Habitat's MP3D
    /// turn undone, for writing files in Matterport's z-up frame).
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_scene::UpAxis;
    /// let p = Vec3::new(1.0, 2.0, 3.0);
    /// assert_eq!(UpAxis::Z.to_y_up(UpAxis::Z.from_y_up(p)), p);
    /// ```
    pub fn from_y_up(self, point: Vec3) -> Vec3 {
        match self {
            UpAxis::Y => point,
            UpAxis::Z => Vec3::new(point.x, -point.z, point.y),
        }
    }
}

/// Which faces of a box to emit: a face hidden against a neighbour is better left out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoxFaces {
    pub neg_x: bool,
    pub pos_x: bool,
    pub neg_y: bool,
    pub pos_y: bool,
    pub neg_z: bool,
    pub pos_z: bool,
}

impl BoxFaces {
    pub const ALL: BoxFaces = BoxFaces {
        neg_x: true,
        pos_x: true,
        neg_y: true,
        pos_y: true,
        neg_z: true,
        pos_z: true,
    };
}

impl Mesh {
    /// The mesh turned from `up` into the y-up frame.
    pub fn with_up(mut self, up: UpAxis) -> Mesh {
        if up != UpAxis::Y {
            for t in &mut self.triangles {
                t.v = t.v.map(|p| up.to_y_up(p));
            }
        }
        self
    }

    /// The y-up mesh turned into `up`'s frame (the inverse of [`Mesh::with_up`]).
    pub fn to_up(mut self, up: UpAxis) -> Mesh {
        if up != UpAxis::Y {
            for t in &mut self.triangles {
                t.v = t.v.map(|p| up.from_y_up(p));
            }
        }
        self
    }

    pub fn new() -> Mesh {
        Mesh::default()
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The box around every vertex (empty for an empty mesh).
    pub fn aabb(&self) -> Aabb {
        let mut b = Aabb::empty();
        for t in &self.triangles {
            t.v.iter().for_each(|p| b.grow(*p));
        }
        b
    }

    /// Appends a quad `a b c d` (counter-clockwise seen from the front) as two triangles.
    pub fn push_quad(&mut self, q: [Vec3; 4], class: Class, instance: u32, color: [u8; 3]) {
        let tri = |v| Triangle {
            v,
            class,
            instance,
            color,
        };
        self.triangles.push(tri([q[0], q[1], q[2]]));
        self.triangles.push(tri([q[0], q[2], q[3]]));
    }

    /// Appends the chosen faces of an axis-aligned box, normals pointing out.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_scene::{Aabb, BoxFaces, Class, Mesh};
    /// let mut m = Mesh::new();
    /// m.push_box(&Aabb::from_corners(Vec3::ZERO, Vec3::ONE), BoxFaces::ALL, Class::TABLE, 3, [200, 100, 0]);
    /// assert_eq!(m.len(), 12);
    /// ```
    pub fn push_box(
        &mut self,
        b: &Aabb,
        faces: BoxFaces,
        class: Class,
        instance: u32,
        color: [u8; 3],
    ) {
        let (lo, hi) = (b.min, b.max);
        let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        let mut quad = |on: bool, q: [Vec3; 4]| {
            if on {
                self.push_quad(q, class, instance, color);
            }
        };
        quad(
            faces.neg_x,
            [
                p(lo.x, lo.y, lo.z),
                p(lo.x, lo.y, hi.z),
                p(lo.x, hi.y, hi.z),
                p(lo.x, hi.y, lo.z),
            ],
        );
        quad(
            faces.pos_x,
            [
                p(hi.x, lo.y, hi.z),
                p(hi.x, lo.y, lo.z),
                p(hi.x, hi.y, lo.z),
                p(hi.x, hi.y, hi.z),
            ],
        );
        quad(
            faces.neg_y,
            [
                p(lo.x, lo.y, lo.z),
                p(hi.x, lo.y, lo.z),
                p(hi.x, lo.y, hi.z),
                p(lo.x, lo.y, hi.z),
            ],
        );
        quad(
            faces.pos_y,
            [
                p(lo.x, hi.y, hi.z),
                p(hi.x, hi.y, hi.z),
                p(hi.x, hi.y, lo.z),
                p(lo.x, hi.y, lo.z),
            ],
        );
        quad(
            faces.neg_z,
            [
                p(hi.x, lo.y, lo.z),
                p(lo.x, lo.y, lo.z),
                p(lo.x, hi.y, lo.z),
                p(hi.x, hi.y, lo.z),
            ],
        );
        quad(
            faces.pos_z,
            [
                p(lo.x, lo.y, hi.z),
                p(hi.x, lo.y, hi.z),
                p(hi.x, hi.y, hi.z),
                p(lo.x, hi.y, hi.z),
            ],
        );
    }

    /// The distinct classes present, in class order.
    pub fn classes(&self) -> Vec<Class> {
        let mut seen = [false; crate::class::NAMES.len()];
        for t in &self.triangles {
            if let Some(s) = seen.get_mut(t.class.index()) {
                *s = true;
            }
        }
        (0..seen.len())
            .filter(|i| seen[*i])
            .map(|i| Class(i as u8))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_normals_point_out() {
        let mut m = Mesh::new();
        let b = Aabb::from_corners(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(1.0, 3.0, 5.0));
        m.push_box(&b, BoxFaces::ALL, Class::WALL, 1, [0, 0, 0]);
        for t in &m.triangles {
            let centroid = (t.v[0] + t.v[1] + t.v[2]) / 3.0;
            assert!(t.normal().dot(centroid - b.center()) > 0.0, "{t:?}");
        }
        assert_eq!(m.aabb(), b);
    }
}
