//! Primary rays a tile at a time: one BVH traversal per tile, culled by the tile's frustum.
//!
//! All primary rays share the camera origin. A tile's rays fill a pyramid whose four side
//! planes pass through the origin, so a box or triangle entirely outside one of them is missed
//! by every ray of the tile; a box entirely farther (along the optical axis) than the tile's
//! farthest hit so far cannot improve any of them. A triangle that survives is checked against
//! each 8 x 8 block of the tile by its outline (below), and each block it may cover is tested
//! against all its rays at once, with the triangle's Plücker edges computed once
//! ([`Plucker`]): four dot products and a division per ray, over structure-of-arrays lanes that
//! LLVM vectorises.
//!
//! Each lane evaluates exactly the single-ray expressions, and ties go to the lowest mesh index
//! in both paths, so a tile reports the same hit as [`Bvh::intersect`] for every pixel.

use crate::bvh::{Bvh, MAX_DEPTH};
use crate::camera::Camera;
use crate::plucker::{accept, dot, Plucker};
use glam::Vec3;

/// Tile side in pixels: one traversal per tile. 16 measured faster than 8 (fewer node visits)
/// once blocks keep the per-ray work local.
pub(crate) const TILE: usize = 16;
/// Block side in pixels: the unit of the per-ray loop.
const BLOCK: usize = 8;
const BLOCKS_PER_SIDE: usize = TILE / BLOCK;
const BLOCKS: usize = BLOCKS_PER_SIDE * BLOCKS_PER_SIDE;
const BLOCK_LANES: usize = BLOCK * BLOCK;
/// Rays per tile.
pub(crate) const LANES: usize = TILE * TILE;
/// Corner points per side of the block grid.
const GRID: usize = BLOCKS_PER_SIDE + 1;
/// Mesh index reported for a ray that has hit nothing.
pub(crate) const MISS: u32 = u32::MAX;
/// The same inside the lanes, which hold mesh indices as `i32`: SSE2 compares signed 32-bit
/// integers natively but not unsigned ones, and no mesh that fits in memory reaches 2^31
/// triangles.
const LANE_MISS: i32 = i32::MAX;
/// Relative slack on the far cull, so that rounding in a box's depth never culls a triangle
/// whose hit ties the tile's farthest one.
const FAR_SLACK: f32 = 1e-5;
/// Relative rounding allowance of the outline test, far above the few ulps a lane's edge
/// function can be off by, so the test never rejects a triangle a lane would hit.
const OUTLINE_SLACK: f32 = 1e-5;
/// How far behind the camera (m) a box may reach and still count as behind it.
const NEAR_SLACK_M: f32 = 1e-4;

/// The pixels of one tile: `cols` x `rows` (at most `TILE` each) from (`col0`, `row0`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TileRect {
    pub col0: u32,
    pub row0: u32,
    pub cols: u32,
    pub rows: u32,
}

impl TileRect {
    /// The offset in the tile of `lane`: lanes go block by block, row-major within a block.
    fn offset(lane: usize) -> (u32, u32) {
        let (block, k) = (lane / BLOCK_LANES, lane % BLOCK_LANES);
        let i = (block % BLOCKS_PER_SIDE) * BLOCK + k % BLOCK;
        let j = (block / BLOCKS_PER_SIDE) * BLOCK + k / BLOCK;
        (i as u32, j as u32)
    }

    /// True when `lane` is a pixel of the tile rather than padding past the image's edge.
    pub fn holds(&self, lane: usize) -> bool {
        let (i, j) = TileRect::offset(lane);
        i < self.cols && j < self.rows
    }

    /// The pixel of `lane`; padding lanes repeat the tile's last column or row, so every lane
    /// holds a real ray inside the frustum.
    pub fn pixel(&self, lane: usize) -> (u32, u32) {
        let (i, j) = TileRect::offset(lane);
        (self.col(i), self.row(j))
    }

    /// The image column of the tile's column `i` (padding repeats the last).
    fn col(&self, i: u32) -> u32 {
        self.col0 + i.min(self.cols - 1)
    }

    /// The image row of the tile's row `j` (padding repeats the last).
    fn row(&self, j: u32) -> u32 {
        self.row0 + j.min(self.rows - 1)
    }

    /// True when block `b` holds some pixel (a partial tile may have blocks of padding only).
    fn block_live(&self, b: usize) -> bool {
        let (bx, by) = (b % BLOCKS_PER_SIDE, b / BLOCKS_PER_SIDE);
        ((bx * BLOCK) as u32) < self.cols && ((by * BLOCK) as u32) < self.rows
    }

    /// The pixel-edge coordinate of grid line `g` along a side of `len` pixels from `start`.
    fn grid_line(start: u32, len: u32, g: usize) -> f32 {
        (start + ((g * BLOCK) as u32).min(len)) as f32
    }
}

/// A tile's rays and their closest hits, one lane per ray, grouped by block.
pub(crate) struct Packet {
    dx: [[f32; BLOCK_LANES]; BLOCKS],
    dy: [[f32; BLOCK_LANES]; BLOCKS],
    dz: [[f32; BLOCK_LANES]; BLOCKS],
    /// Hit parameter (z-depth) of the closest hit; infinite for a miss.
    t: [[f32; BLOCK_LANES]; BLOCKS],
    /// Mesh index of the closest hit's triangle; [`LANE_MISS`] for a miss.
    id: [[i32; BLOCK_LANES]; BLOCKS],
    /// Per block, its farthest closest-hit (infinite while a ray has none): a triangle
    /// entirely beyond it cannot improve the block.
    block_far: [f32; BLOCKS],
}

impl Packet {
    fn new(cam: &Camera, rect: &TileRect) -> Packet {
        let mut p = Packet {
            dx: [[0.0; BLOCK_LANES]; BLOCKS],
            dy: [[0.0; BLOCK_LANES]; BLOCKS],
            dz: [[0.0; BLOCK_LANES]; BLOCKS],
            t: [[f32::INFINITY; BLOCK_LANES]; BLOCKS],
            id: [[LANE_MISS; BLOCK_LANES]; BLOCKS],
            block_far: [f32::INFINITY; BLOCKS],
        };
        // `Camera::ray` split: x depends on the column only, y on the row only.
        let xs: [f32; TILE] = std::array::from_fn(|i| cam.ndc_x(rect.col(i as u32)));
        let ys: [f32; TILE] = std::array::from_fn(|j| cam.ndc_y(rect.row(j as u32)));
        for lane in 0..LANES {
            let (i, j) = TileRect::offset(lane);
            let d = cam.to_world(Vec3::new(xs[i as usize], ys[j as usize], -1.0));
            let (b, k) = (lane / BLOCK_LANES, lane % BLOCK_LANES);
            (p.dx[b][k], p.dy[b][k], p.dz[b][k]) = (d.x, d.y, d.z);
        }
        p
    }

    /// The ray of `lane`.
    pub fn dir(&self, lane: usize) -> Vec3 {
        let (b, k) = (lane / BLOCK_LANES, lane % BLOCK_LANES);
        Vec3::new(self.dx[b][k], self.dy[b][k], self.dz[b][k])
    }

    /// The closest hit of `lane`: z-depth and mesh index ([`MISS`], infinite for none).
    pub fn hit(&self, lane: usize) -> (f32, u32) {
        let (b, k) = (lane / BLOCK_LANES, lane % BLOCK_LANES);
        let id = self.id[b][k];
        (self.t[b][k], if id == LANE_MISS { MISS } else { id as u32 })
    }

    /// Tests block `b` against one triangle and updates its farthest hit; true when some lane
    /// improved.
    #[inline]
    fn test_block(&mut self, p: &Plucker, id: i32, b: usize) -> bool {
        let improved = self.test(p, id, b);
        if improved {
            self.block_far[b] = self.t[b]
                .iter()
                .fold(0.0, |m, &t| if t > m { t } else { m });
        }
        improved
    }

    /// Tests every lane of block `b` against one triangle; true when some lane improved.
    /// The body is the lane form of [`Plucker::t_along`] plus the closest-hit rule.
    #[inline]
    fn test(&mut self, p: &Plucker, id: i32, b: usize) -> bool {
        let [e0, e1, e2] = p.edges;
        let n = p.normal;
        let (dx, dy, dz) = (&self.dx[b], &self.dy[b], &self.dz[b]);
        let (best_t, best_id) = (&mut self.t[b], &mut self.id[b]);
        let mut any = 0u32;
        for i in 0..BLOCK_LANES {
            let (x, y, z) = (dx[i], dy[i], dz[i]);
            let w0 = (x * e0.x + y * e0.y) + z * e0.z;
            let w1 = (x * e1.x + y * e1.y) + z * e1.z;
            let w2 = (x * e2.x + y * e2.y) + z * e2.z;
            let t = p.plane / ((x * n.x + y * n.y) + z * n.z);
            let closer = (t < best_t[i]) | ((t == best_t[i]) & (id < best_id[i]));
            let hit = accept(w0, w1, w2, t) & closer;
            best_t[i] = if hit { t } else { best_t[i] };
            best_id[i] = if hit { id } else { best_id[i] };
            any |= hit as u32;
        }
        any != 0
    }

    /// The farthest closest-hit over the live blocks (infinite while some ray has no hit).
    fn farthest(&self, live: u32) -> f32 {
        (0..BLOCKS)
            .filter(|&b| live & (1 << b) != 0)
            .fold(0.0, |m, b| {
                if self.block_far[b] > m {
                    self.block_far[b]
                } else {
                    m
                }
            })
    }
}

/// The tile's pyramid: four side planes through the origin (normals pointing in), the corner
/// rays of its blocks, and the optical axis for the near and far culls.
struct Frustum {
    origin: Vec3,
    planes: [Vec3; 4],
    /// `planes` with each component's absolute value, for the box test.
    planes_abs: [Vec3; 4],
    forward_abs: Vec3,
    /// Directions through the block corners (pixel edges), `grid[gy][gx]`: every ray of a block
    /// is a positive combination of its four corners.
    grid: [[Vec3; GRID]; GRID],
    /// Largest corner component, to scale the rounding allowance of the outline test.
    grid_scale: f32,
    /// Which blocks hold pixels, bit `b` for block `b`.
    live: u32,
    forward: Vec3,
    /// The direction of the tile's central ray, for visiting the nearer child first.
    centre: Vec3,
}

impl Frustum {
    /// The pyramid through the tile's outer pixel edges, half a pixel beyond its outer ray
    /// centres, a margin that absorbs rounding.
    fn new(cam: &Camera, rect: &TileRect) -> Frustum {
        let grid: [[Vec3; GRID]; GRID] = std::array::from_fn(|gy| {
            let row = TileRect::grid_line(rect.row0, rect.rows, gy);
            std::array::from_fn(|gx| {
                let (x, y) = cam.ndc(TileRect::grid_line(rect.col0, rect.cols, gx), row);
                cam.to_world(Vec3::new(x, y, -1.0))
            })
        });
        let last = GRID - 1;
        let k = [grid[0][0], grid[0][last], grid[last][last], grid[last][0]];
        let centre = (k[0] + k[1] + k[2] + k[3]) * 0.25;
        let planes = [0, 1, 2, 3].map(|i| {
            let n = k[i].cross(k[(i + 1) % 4]);
            if n.dot(centre) < 0.0 {
                -n
            } else {
                n
            }
        });
        let grid_scale = grid
            .iter()
            .flatten()
            .map(|c| c.abs().max_element())
            .fold(0.0, f32::max);
        let live = (0..BLOCKS)
            .filter(|&b| rect.block_live(b))
            .map(|b| 1u32 << b)
            .sum();
        Frustum {
            origin: cam.origin,
            planes,
            planes_abs: planes.map(Vec3::abs),
            forward_abs: cam.forward().abs(),
            grid,
            grid_scale,
            live,
            forward: cam.forward(),
            centre,
        }
    }

    /// False when the box `lo..hi` is certainly missed by every ray of the tile within
    /// `t_far` (z-depth).
    #[inline]
    fn sees_box(&self, lo: Vec3, hi: Vec3, t_far: f32) -> bool {
        let c = (lo + hi) * 0.5 - self.origin;
        let h = (hi - lo) * 0.5;
        // The box's farthest extent along each inward normal is `n · c + |n| · h`.
        let mut outside = false;
        for (n, n_abs) in self.planes.iter().zip(&self.planes_abs) {
            outside |= n.dot(c) + n_abs.dot(h) < 0.0;
        }
        let depth = self.forward.dot(c);
        let reach = self.forward_abs.dot(h);
        let behind = depth + reach < -NEAR_SLACK_M;
        let beyond = depth - reach > t_far * (1.0 + FAR_SLACK);
        !(outside | behind | beyond)
    }

    /// The triangle's nearest depth (vertices relative to the origin), or `None` when it is
    /// certainly missed.
    #[inline]
    fn sees_triangle(&self, a: Vec3, b: Vec3, c: Vec3, t_far: f32) -> Option<f32> {
        let outside = self
            .planes
            .iter()
            .any(|p| p.dot(a) < 0.0 && p.dot(b) < 0.0 && p.dot(c) < 0.0);
        let f = self.forward;
        let (da, db, dc) = (f.dot(a), f.dot(b), f.dot(c));
        let t_cull = t_far * (1.0 + FAR_SLACK);
        let behind = (da < -NEAR_SLACK_M) & (db < -NEAR_SLACK_M) & (dc < -NEAR_SLACK_M);
        let beyond = (da > t_cull) & (db > t_cull) & (dc > t_cull);
        let nearest = min3(da, db, dc);
        (!(outside | behind | beyond)).then_some(nearest)
    }

    /// The live blocks the triangle's outline may cover, bit `b` for block `b`.
    ///
    /// A ray hits when its three edge functions share the sign of `d · n`. Where that sign is
    /// the same at a block's four corners, an edge whose function has the opposite sign at all
    /// four (by more than rounding) has it at every ray of the block, which are positive
    /// combinations of the corners: the block is outside the outline.
    #[inline]
    fn blocks_covered(&self, p: &Plucker) -> u32 {
        let facing = self.grid.map(|row| row.map(|k| dot(k, p.normal)));
        let values = p.edges.map(|e| self.grid.map(|row| row.map(|k| dot(k, e))));
        let allowance = p
            .edges
            .map(|e| OUTLINE_SLACK * self.grid_scale * e.abs().element_sum());
        let mut mask = 0;
        for b in 0..BLOCKS {
            let (bx, by) = (b % BLOCKS_PER_SIDE, b / BLOCKS_PER_SIDE);
            let at = |m: &[[f32; GRID]; GRID]| {
                [m[by][bx], m[by][bx + 1], m[by + 1][bx], m[by + 1][bx + 1]]
            };
            let f = at(&facing);
            let sign = if f.iter().all(|&v| v > 0.0) {
                1.0
            } else if f.iter().all(|&v| v < 0.0) {
                -1.0
            } else {
                0.0
            };
            let outside = (0..3).any(|e| at(&values[e]).iter().all(|&w| sign * w < -allowance[e]));
            if !outside {
                mask |= 1 << b;
            }
        }
        mask & self.live
    }
}

fn min3(a: f32, b: f32, c: f32) -> f32 {
    let ab = if a < b { a } else { b };
    if ab < c {
        ab
    } else {
        c
    }
}

/// Casts the rays of one tile and returns their closest hits.
pub(crate) fn trace(bvh: &Bvh, cam: &Camera, rect: &TileRect) -> Packet {
    let mut packet = Packet::new(cam, rect);
    let frustum = Frustum::new(cam, rect);
    let mut t_far = f32::INFINITY;
    let mut stack = [0usize; MAX_DEPTH + 2];
    let mut top = 1;
    while top > 0 {
        top -= 1;
        let at = stack[top];
        let node = &bvh.nodes[at];
        if !frustum.sees_box(node.lo, node.hi, t_far) {
            continue;
        }
        if node.is_leaf() {
            let range = node.offset as usize..(node.offset + node.count()) as usize;
            if test_leaf(bvh, range, &frustum, &mut packet, t_far) {
                t_far = packet.farthest(frustum.live);
            }
            continue;
        }
        let (mut near, mut far) = (at + 1, node.offset as usize);
        if frustum.centre[node.axis()] < 0.0 {
            (near, far) = (far, near);
        }
        stack[top] = far;
        stack[top + 1] = near;
        top += 2;
    }
    packet
}

/// Tests the leaf's triangles that the frustum keeps against the blocks they may cover; true
/// when some lane improved.
fn test_leaf(
    bvh: &Bvh,
    range: std::ops::Range<usize>,
    frustum: &Frustum,
    packet: &mut Packet,
    t_far: f32,
) -> bool {
    let mut improved = false;
    let o = frustum.origin;
    for k in range {
        let v = &bvh.tris[k];
        let Some(nearest) = frustum.sees_triangle(v[0] - o, v[1] - o, v[2] - o, t_far) else {
            continue;
        };
        let p = Plucker::new(v, o);
        let mask = frustum.blocks_covered(&p);
        for b in (0..BLOCKS).filter(|b| mask & (1 << b) != 0) {
            if nearest <= packet.block_far[b] * (1.0 + FAR_SLACK) {
                improved |= packet.test_block(&p, bvh.ids[k] as i32, b);
            }
        }
    }
    improved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::CameraSpec;
    use sasra_scene::Pose;

    #[test]
    fn partial_tiles_repeat_their_last_pixel() {
        let rect = TileRect {
            col0: 8,
            row0: 16,
            cols: 3,
            rows: 2,
        };
        assert_eq!(rect.pixel(0), (8, 16));
        assert_eq!(rect.pixel(2), (10, 16));
        assert_eq!(rect.pixel(7), (10, 16));
        assert_eq!(rect.pixel(BLOCK), (8, 17));
        assert_eq!(rect.pixel(LANES - 1), (10, 17));
        assert!(rect.holds(2) && !rect.holds(3) && !rect.holds(BLOCK_LANES));
        assert!(rect.block_live(0) && !rect.block_live(1) && !rect.block_live(2));
    }

    #[test]
    fn every_ray_of_a_tile_is_inside_its_frustum() {
        let spec = CameraSpec::square(37);
        let cam = Camera::new(&Pose::from_yaw(Vec3::new(1.0, 0.0, 2.0), 0.7), &spec);
        let rect = TileRect {
            col0: 32,
            row0: 8,
            cols: 5,
            rows: 8,
        };
        let f = Frustum::new(&cam, &rect);
        let packet = Packet::new(&cam, &rect);
        for lane in 0..LANES {
            let d = packet.dir(lane);
            assert!(f.planes.iter().all(|p| p.dot(d) > 0.0), "lane {lane}");
        }
    }
}
