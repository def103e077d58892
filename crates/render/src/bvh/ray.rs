//! Single-ray queries: closest hit and any hit.

use super::{Bvh, Hit, Node, MAX_DEPTH};
use crate::plucker::Plucker;
use glam::Vec3;

/// Robust slab tests (Ize, "Robust BVH ray traversal", 2013): the exit distance is widened by
/// `1 + 2 gamma(3)` so rounding never culls a box the ray touches, as happens for a ray that
/// meets a flat box (a single wall quad) exactly at its rim.
const EXIT_WIDEN: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Relative slack on the closest-hit cull: a box whose entry is past the best hit by rounding
/// alone is still visited, so a triangle tying the best hit is found whatever the order.
const TIE_SLACK: f32 = 1e-5;

/// A ray with what the slab test needs precomputed.
struct SlabRay {
    origin: Vec3,
    dir: Vec3,
    inv: [f32; 3],
    /// Axes the ray does not move along (zero or denormal direction component: `1/d` is
    /// infinite). On those the slab test is a containment test of the origin, which avoids
    /// the `0 * inf = NaN` of a ray lying exactly in a box's face.
    parallel: [bool; 3],
}

impl SlabRay {
    fn new(origin: Vec3, dir: Vec3) -> SlabRay {
        let inv = [1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z];
        SlabRay {
            origin,
            dir,
            inv,
            parallel: inv.map(|i| !i.is_finite()),
        }
    }

    /// True when the ray meets `node`'s box within `[0, t_max]` (widened for rounding).
    #[inline]
    fn meets(&self, node: &Node, t_max: f32) -> bool {
        let (mut near, mut far) = (0.0f32, t_max * (1.0 + TIE_SLACK));
        for axis in 0..3 {
            let o = self.origin[axis];
            let (lo, hi) = (node.lo[axis], node.hi[axis]);
            if self.parallel[axis] {
                if o < lo || o > hi {
                    return false;
                }
                continue;
            }
            let t0 = (lo - o) * self.inv[axis];
            let t1 = (hi - o) * self.inv[axis];
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1) * EXIT_WIDEN);
        }
        near <= far
    }

    /// The children of inner node `at` in the order the ray meets them.
    #[inline]
    fn order(&self, bvh: &Bvh, at: usize) -> (usize, usize) {
        let node = &bvh.nodes[at];
        let (first, second) = (at + 1, node.offset as usize);
        if self.dir[node.axis()] < 0.0 {
            (second, first)
        } else {
            (first, second)
        }
    }
}

/// The best hit so far: smallest `t`, ties to the lowest mesh index so that the answer does
/// not depend on traversal order.
#[derive(Clone, Copy)]
struct Best {
    t: f32,
    id: u32,
    slot: usize,
}

impl Bvh {
    /// The closest hit with `0 < t <= t_max` along `dir` (any length, not necessarily unit;
    /// `t` is in units of it), or `None`. Both faces of a triangle count; edges are inclusive.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let ray = SlabRay::new(origin, dir);
        let mut best = Best {
            t: t_max,
            id: u32::MAX,
            slot: usize::MAX,
        };
        self.walk(&ray, t_max, |slot| {
            self.test_closest(&ray, slot, &mut best);
            best.t
        });
        (best.slot != usize::MAX).then(|| self.hit_at(&ray, best))
    }

    /// True when some triangle is hit with `0 < t <= t_max` (a shadow or line-of-sight query;
    /// stops at the first hit found).
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        let ray = SlabRay::new(origin, dir);
        let mut found = false;
        self.walk(&ray, t_max, |slot| {
            let node = &self.nodes[slot];
            let range = node.offset as usize..(node.offset + node.count()) as usize;
            found = range.into_iter().any(|k| {
                let t = Plucker::new(&self.tris[k], origin).t_along(dir);
                t.is_some_and(|t| t <= t_max)
            });
            if found {
                -1.0
            } else {
                t_max
            }
        });
        found
    }

    /// Visits the leaves the ray meets within `t_max`, near first; `leaf(slot)` returns the
    /// new `t_max` (negative stops the walk).
    fn walk(&self, ray: &SlabRay, mut t_max: f32, mut leaf: impl FnMut(usize) -> f32) {
        let mut stack = [0usize; MAX_DEPTH + 2];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let at = stack[top];
            let node = &self.nodes[at];
            if !ray.meets(node, t_max) {
                continue;
            }
            if node.is_leaf() {
                t_max = leaf(at);
                if t_max < 0.0 {
                    return;
                }
            } else {
                let (near, far) = ray.order(self, at);
                stack[top] = far;
                stack[top + 1] = near;
                top += 2;
            }
        }
    }

    fn test_closest(&self, ray: &SlabRay, slot: usize, best: &mut Best) {
        let node = &self.nodes[slot];
        for k in node.offset as usize..(node.offset + node.count()) as usize {
            let Some(t) = Plucker::new(&self.tris[k], ray.origin).t_along(ray.dir) else {
                continue;
            };
            let id = self.ids[k];
            if t < best.t || (t == best.t && id < best.id) {
                *best = Best { t, id, slot: k };
            }
        }
    }

    fn hit_at(&self, ray: &SlabRay, best: Best) -> Hit {
        let (u, v) = Plucker::new(&self.tris[best.slot], ray.origin).barycentric(ray.dir);
        Hit {
            t: best.t,
            triangle: best.id,
            u,
            v,
        }
    }
}
