//! Geometry shared by every stage: boxes, poses and Habitat's frame conventions.
//!
//! Habitat's frame: y is up, the agent looks along -z at identity rotation, rotations are
//! quaternions written `[x, y, z, w]`. A positive rotation about +y turns the agent left.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// An axis-aligned box, `min <= max` on every axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The box spanning two corners given in any order.
    pub fn from_corners(a: Vec3, b: Vec3) -> Aabb {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The empty box: growing it by a point gives that point.
    pub fn empty() -> Aabb {
        Aabb {
            min: Vec3::splat(f32::INFINITY),
            max: Vec3::splat(f32::NEG_INFINITY),
        }
    }

    /// True when no point has been added.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// The smallest box holding this one and `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// True when the interiors overlap (touching faces do not count).
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.x < other.max.x
            && other.min.x < self.max.x
            && self.min.y < other.max.y
            && other.min.y < self.max.y
            && self.min.z < other.max.z
            && other.min.z < self.max.z
    }

    /// True when `p` lies inside or on the boundary.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// Height of the camera above the agent's floor position (VLN-CE: 1.25 m).
pub const CAMERA_HEIGHT_M: f32 = 1.25;

/// Where an agent stands and which way it faces: `position` is on the floor (Habitat's
/// convention), `rotation` takes agent coordinates to world coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Vec3,
    pub rotation: Quat,
}

impl Pose {
    /// A pose standing at `position` turned `yaw_rad` about +y (left is positive) from -z.
    pub fn from_yaw(position: Vec3, yaw_rad: f32) -> Pose {
        Pose {
            position,
            rotation: Quat::from_rotation_y(yaw_rad),
        }
    }

    /// The turn about +y from -z (radians, in (-pi, pi]); pitch and roll are ignored.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_scene::Pose;
    /// let p = Pose::from_yaw(Vec3::ZERO, 0.5);
    /// assert!((p.yaw_rad() - 0.5).abs() < 1e-6);
    /// ```
    pub fn yaw_rad(&self) -> f32 {
        let f = self.forward();
        (-f.x).atan2(-f.z)
    }

    /// The unit direction the agent faces, projected on the floor plane.
    pub fn forward(&self) -> Vec3 {
        let f = self.rotation * Vec3::NEG_Z;
        let flat = Vec3::new(f.x, 0.0, f.z);
        flat.try_normalize().unwrap_or(Vec3::NEG_Z)
    }

    /// The camera's position: `CAMERA_HEIGHT_M` above the floor position.
    pub fn camera_position(&self) -> Vec3 {
        self.position + Vec3::Y * CAMERA_HEIGHT_M
    }
}

/// Why a rotation given as `[x, y, z, w]` was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RotationError {
    #[error("rotation has a non-finite component")]
    NonFinite,
    #[error("rotation has zero norm; expected a unit quaternion [x, y, z, w]")]
    ZeroNorm,
}

/// A unit quaternion from Habitat's `[x, y, z, w]` order, normalised; refuses zero-norm and
/// non-finite input.
///
/// ```
/// use sasra_scene::geom::quat_from_xyzw;
/// let q = quat_from_xyzw([0.0, 0.0, 0.0, 2.0]).unwrap();
/// assert_eq!(q, glam::Quat::IDENTITY);
/// assert!(quat_from_xyzw([0.0; 4]).is_err());
/// ```
pub fn quat_from_xyzw(xyzw: [f32; 4]) -> Result<Quat, RotationError> {
    if xyzw.iter().any(|c| !c.is_finite()) {
        return Err(RotationError::NonFinite);
    }
    let q = Quat::from_xyzw(xyzw[0], xyzw[1], xyzw[2], xyzw[3]);
    let n = q.length();
    if n < 1e-6 {
        return Err(RotationError::ZeroNorm);
    }
    Ok(q / n)
}

/// Habitat's `[x, y, z, w]` order of a quaternion.
pub fn quat_to_xyzw(q: Quat) -> [f32; 4] {
    [q.x, q.y, q.z, q.w]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_left_is_positive_yaw() {
        let p = Pose::from_yaw(Vec3::ZERO, std::f32::consts::FRAC_PI_2);
        // Facing -z and turning left by 90 deg faces -x.
        assert!((p.forward() - Vec3::NEG_X).length() < 1e-6);
    }

    #[test]
    fn aabb_overlap_excludes_touching() {
        let a = Aabb::from_corners(Vec3::ZERO, Vec3::ONE);
        let b = Aabb::from_corners(Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 1.0));
        assert!(!a.overlaps(&b));
        assert!(a.overlaps(&Aabb::from_corners(Vec3::splat(0.5), Vec3::splat(1.5))));
    }
}
