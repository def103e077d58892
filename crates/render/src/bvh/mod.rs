//! A bounding volume hierarchy over a mesh's triangles, written here rather than taken from a
//! crate so that its edge cases are ours to test: axis-aligned rays (zero direction
//! components) and rays grazing shared edges must never fall through.
//!
//! Built by binned SAH ([`build`]), stored flattened in depth-first order (an inner node's first
//! child follows it), leaves of a few triangles. Single-ray queries are in [`ray`]; the camera's
//! tile traversal is in [`crate::tile`].

mod build;
mod ray;

use glam::Vec3;
use sasra_scene::Mesh;

/// The closest hit of a ray: `t` in units of the direction's length (for a unit direction,
/// metres), the mesh index of the triangle, and the barycentric weights `u`, `v` of its
/// vertices 1 and 2 (the hit point is `(1 - u - v) v0 + u v1 + v v2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub triangle: u32,
    pub u: f32,
    pub v: f32,
}

/// One flattened node (32 bytes, two to a cache line).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    pub lo: Vec3,
    pub hi: Vec3,
    /// Leaf: the first triangle in leaf order. Inner: the index of the second child.
    pub offset: u32,
    /// `count << 2 | axis`: triangles in the leaf (0 for an inner node) and the split axis.
    meta: u32,
}

impl Node {
    pub fn leaf(lo: Vec3, hi: Vec3, first: u32, count: u32) -> Node {
        Node {
            lo,
            hi,
            offset: first,
            meta: count << 2,
        }
    }

    pub fn inner(lo: Vec3, hi: Vec3, second_child: u32, axis: usize) -> Node {
        Node {
            lo,
            hi,
            offset: second_child,
            meta: axis as u32,
        }
    }

    /// Triangles in the leaf; 0 for an inner node.
    #[inline]
    pub fn count(&self) -> u32 {
        self.meta >> 2
    }

    /// True for a leaf. An empty tree is a root leaf with no triangles; an inner node's
    /// second child is never the root, so `offset == 0` with no triangles means that leaf.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count() > 0 || self.offset == 0
    }

    /// The axis the children were split on (inner nodes only).
    #[inline]
    pub fn axis(&self) -> usize {
        (self.meta & 3) as usize
    }
}

/// A BVH over triangles, owning them in leaf order.
///
/// ```
/// use glam::Vec3;
/// use sasra_render::Bvh;
/// use sasra_scene::{Aabb, BoxFaces, Class, Mesh};
/// let mut mesh = Mesh::new();
/// let cube = Aabb::from_corners(Vec3::splat(-1.0), Vec3::ONE);
/// mesh.push_box(&cube, BoxFaces::ALL, Class::WALL, 1, [0; 3]);
/// let bvh = Bvh::new(&mesh);
/// let hit = bvh.intersect(Vec3::ZERO, Vec3::X, f32::INFINITY).unwrap();
/// assert_eq!(hit.t, 1.0);
/// assert!(bvh.occluded(Vec3::ZERO, Vec3::NEG_Y, 2.0));
/// assert!(!bvh.occluded(Vec3::ZERO, Vec3::NEG_Y, 0.5));
/// ```
#[derive(Clone)]
pub struct Bvh {
    pub(crate) nodes: Vec<Node>,
    /// Vertices in leaf order.
    pub(crate) tris: Vec<[Vec3; 3]>,
    /// The mesh index of each triangle in leaf order.
    pub(crate) ids: Vec<u32>,
}

/// Deepest tree the builder makes; traversal stacks are sized from it.
pub(crate) const MAX_DEPTH: usize = 60;

impl Bvh {
    /// Builds the hierarchy over every triangle of `mesh` (deterministic: same mesh, same tree).
    pub fn new(mesh: &Mesh) -> Bvh {
        let tris: Vec<[Vec3; 3]> = mesh.triangles.iter().map(|t| t.v).collect();
        build::build(&tris)
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// True for a BVH over no triangles (every query misses).
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Number of nodes, inner and leaf.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

impl std::fmt::Debug for Bvh {
    /// A summary: the full node list would drown any struct that holds a BVH.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bvh")
            .field("triangles", &self.tris.len())
            .field("nodes", &self.nodes.len())
            .finish()
    }
}

#[cfg(test)]
mod tests;
