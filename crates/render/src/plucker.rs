//! The ray-triangle test, in the shared-origin Plücker form (Embree's watertight variant).
//!
//! With the vertices taken relative to the ray origin, `a = v0 - o`, `b = v1 - o`,
//! `c = v2 - o`, the ray `o + t d` passes through the triangle exactly when the three edge
//! functions `w_ab = d · (a × b)`, `w_bc = d · (b × c)`, `w_ca = d · (c × a)` share a sign, and
//! it meets the plane at `t = (a · n) / (d · n)`, `n = (v1 - v0) × (v2 - v0)`.
//!
//! Why this form rather than Möller–Trumbore:
//! - It is watertight on shared edges: the neighbour across edge `ab` computes `b × a`, the
//!   exact negation of `a × b` in IEEE arithmetic, so a ray on the edge gets `w = ±0` from both
//!   and the inclusive sign test accepts it on at least one side; no ray falls through a crack.
//! - The cross products and `a · n` depend only on the origin, so for primary rays, which all
//!   share the camera origin, they are computed once per triangle and tile; each ray then costs
//!   four dot products and a division ([`crate::tile`]).
//! - `t` from the face normal rather than from the sum of the edge functions is exact for
//!   axis-aligned faces seen by an unrotated camera: a wall 3 m ahead reads 3.0 at every pixel.
//!
//! Both the single-ray and the tile path evaluate the same expressions in the same order, so
//! they agree bit for bit.

use glam::Vec3;

/// A triangle prepared for rays from one origin: its three edge planes through the origin,
/// its normal and the origin's offset from its plane along the normal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plucker {
    /// `a × b`, `b × c`, `c × a`.
    pub edges: [Vec3; 3],
    /// `(v1 - v0) × (v2 - v0)`, unnormalised.
    pub normal: Vec3,
    /// `(v0 - o) · normal`.
    pub plane: f32,
}

impl Plucker {
    /// Prepares triangle `v` for rays starting at `origin`.
    #[inline]
    pub fn new(v: &[Vec3; 3], origin: Vec3) -> Plucker {
        let (a, b, c) = (v[0] - origin, v[1] - origin, v[2] - origin);
        let normal = (v[1] - v[0]).cross(v[2] - v[0]);
        Plucker {
            edges: [a.cross(b), b.cross(c), c.cross(a)],
            normal,
            plane: dot(a, normal),
        }
    }

    /// The three edge functions for direction `d`, in the fixed order both paths use.
    #[inline]
    pub fn edge_values(&self, d: Vec3) -> [f32; 3] {
        self.edges.map(|e| dot(d, e))
    }

    /// The hit parameter `t > 0` along `d` (in units of `d`'s length), or `None` when the ray
    /// misses, lies in the triangle's plane, or the triangle is behind the origin.
    #[inline]
    pub fn t_along(&self, d: Vec3) -> Option<f32> {
        let [w0, w1, w2] = self.edge_values(d);
        let t = self.plane / dot(d, self.normal);
        accept(w0, w1, w2, t).then_some(t)
    }

    /// Barycentric `(u, v)` of the hit along `d`: weights of vertices 1 and 2.
    pub fn barycentric(&self, d: Vec3) -> (f32, f32) {
        let [w_ab, w_bc, w_ca] = self.edge_values(d);
        let sum = (w_ab + w_bc) + w_ca;
        // `w_ca` vanishes on the edge opposite vertex 1, `w_ab` on the one opposite vertex 2.
        (w_ca / sum, w_ab / sum)
    }
}

/// The acceptance rule shared by every path: the edge functions share a sign (zero counts as
/// either, so edges and vertices are inclusive) and `t` is positive and finite, which also
/// rejects a ray parallel to the plane (`d · n = 0` makes `t` infinite or NaN) and a degenerate
/// triangle. Written with `&` and `|` so the per-ray loop compiles to branch-free vector code.
#[inline(always)]
pub(crate) fn accept(w0: f32, w1: f32, w2: f32, t: f32) -> bool {
    let inside =
        ((w0 >= 0.0) & (w1 >= 0.0) & (w2 >= 0.0)) | ((w0 <= 0.0) & (w1 <= 0.0) & (w2 <= 0.0));
    inside & (t > 0.0) & (t < f32::INFINITY)
}

/// `a · b` summed in the fixed order `(x + y) + z`, so that scalar and lane code agree exactly.
#[inline(always)]
pub(crate) fn dot(a: Vec3, b: Vec3) -> f32 {
    (a.x * b.x + a.y * b.y) + a.z * b.z
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [Vec3; 3] = [
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::new(1.0, 0.0, -2.0),
        Vec3::new(0.0, 1.0, -2.0),
    ];

    #[test]
    fn hit_inside_gives_distance_and_barycentrics() {
        let p = Plucker::new(&TRI, Vec3::ZERO);
        let d = Vec3::new(0.125, 0.25, -1.0);
        assert_eq!(p.t_along(d), Some(2.0));
        let (u, v) = p.barycentric(d);
        assert!((u - 0.25).abs() < 1e-6 && (v - 0.5).abs() < 1e-6, "{u} {v}");
    }

    #[test]
    fn both_sides_are_hit_and_behind_is_not() {
        let p = Plucker::new(&TRI, Vec3::new(0.2, 0.2, -4.0));
        assert_eq!(p.t_along(Vec3::Z), Some(2.0));
        assert_eq!(p.t_along(Vec3::NEG_Z), None);
    }

    #[test]
    fn edges_and_vertices_are_inclusive() {
        let p = Plucker::new(&TRI, Vec3::ZERO);
        for d in [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.25, 0.0, -1.0),
            Vec3::new(0.25, 0.25, -1.0),
        ] {
            assert!(p.t_along(d).is_some(), "{d}");
        }
        assert!(p.t_along(Vec3::new(0.26, 0.26, -1.0)).is_none());
    }

    #[test]
    fn ray_in_the_plane_misses() {
        let p = Plucker::new(&TRI, Vec3::new(-1.0, 0.2, -2.0));
        assert_eq!(p.t_along(Vec3::X), None);
    }
}
