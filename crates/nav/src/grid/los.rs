//! Line of sight over navigable cells: is every cell a segment crosses on the main island?
//!
//! Far from the edge the walk jumps by the distance to the nearest non-navigable cell (a
//! point that close to a navigable centre cannot be in a non-navigable cell); near the edge it
//! steps cell by cell. The field builder calls this for every relaxation, so it must be cheap
//! in open rooms.

use super::NavGrid;
use glam::Vec3;

impl NavGrid {
    /// True when every point of the segment from `a` to `b` (on the floor plane) lies in a
    /// navigable cell.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::wall_room(), &NavConfig::default()).unwrap();
    /// // The inner wall at x = 3 runs from z = 0 to z = 2.5 of the 6 x 4 m room.
    /// assert!(!grid.line_of_sight(Vec3::new(1.0, 0.0, 1.0), Vec3::new(5.0, 0.0, 1.0)));
    /// assert!(grid.line_of_sight(Vec3::new(1.0, 0.0, 3.4), Vec3::new(5.0, 0.0, 3.4)));
    /// ```
    pub fn line_of_sight(&self, a: Vec3, b: Vec3) -> bool {
        self.segment_clear(a.x, a.z, b.x, b.z)
    }

    pub(crate) fn segment_clear(&self, ax: f32, az: f32, bx: f32, bz: f32) -> bool {
        let g = &self.geom;
        let inv = 1.0 / g.cell_size_m;
        let (x0, z0) = ((ax - g.origin_x_m) * inv, (az - g.origin_z_m) * inv);
        let (x1, z1) = ((bx - g.origin_x_m) * inv, (bz - g.origin_z_m) * inv);
        let (nx, nz) = (g.nx as f32, g.nz as f32);
        let on_grid = |x: f32, z: f32| x >= 0.0 && z >= 0.0 && x < nx && z < nz;
        if !(on_grid(x0, z0) && on_grid(x1, z1)) {
            return false;
        }
        let edge = |i: usize, j: usize| {
            if i < g.nx && j < g.nz {
                self.edge_cells[j * g.nx + i]
            } else {
                0.0
            }
        };
        Walk::new(x0, z0, x1, z1).run(edge, g.nx)
    }
}

/// A walk along a segment in grid units (cell `(i, j)` covers `[i, i + 1) x [j, j + 1)`),
/// visiting every cell the segment crosses, jumping ahead where the cell is far from the
/// edge of the navigable space.
struct Walk {
    x0: f32,
    z0: f32,
    dx: f32,
    dz: f32,
    len: f32,
    end: (usize, usize),
}

/// A point within `r` of a cell's centre lies in a cell whose centre is within `r + sqrt 2`
/// (both points are at most half a diagonal from their centres); the margin covers rounding.
const JUMP_SLACK_CELLS: f32 = std::f32::consts::SQRT_2 + 1e-3;

impl Walk {
    fn new(x0: f32, z0: f32, x1: f32, z1: f32) -> Walk {
        let (dx, dz) = (x1 - x0, z1 - z0);
        Walk {
            x0,
            z0,
            dx,
            dz,
            len: (dx * dx + dz * dz).sqrt(),
            end: (x1 as usize, z1 as usize),
        }
    }

    /// True when `edge(i, j)` (the cell's centre distance to the edge, in cells; 0 off the
    /// navigable space) is positive on every cell crossed. The current cell is tracked as
    /// integers, so a point landing on a cell side never rounds back into the cell it left.
    fn run(&self, edge: impl Fn(usize, usize) -> f32, nx: usize) -> bool {
        let (mut i, mut j) = (self.x0 as usize, self.z0 as usize);
        let mut t = 0.0f32;
        // Each step crosses a cell side or jumps at least a cell: more means a bug; refuse.
        for _ in 0..4 * (nx + self.len as usize) + 16 {
            let e = edge(i, j);
            if e <= 0.0 {
                return false;
            }
            if (i, j) == self.end {
                return true;
            }
            let jump = e - JUMP_SLACK_CELLS;
            if jump > 1.0 {
                t += jump / self.len;
                if t >= 1.0 {
                    return edge(self.end.0, self.end.1) > 0.0;
                }
                (i, j) = (
                    (self.x0 + self.dx * t) as usize,
                    (self.z0 + self.dz * t) as usize,
                );
                continue;
            }
            let tx = crossing(i, self.x0, self.dx);
            let tz = crossing(j, self.z0, self.dz);
            if tx.min(tz) > 1.0 {
                // Rounding left the end cell unnamed; the segment ends in this cell.
                return true;
            }
            if tx <= tz {
                t = tx;
                i = i.wrapping_add_signed(if self.dx > 0.0 { 1 } else { -1 });
            } else {
                t = tz;
                j = j.wrapping_add_signed(if self.dz > 0.0 { 1 } else { -1 });
            }
        }
        false
    }
}

/// The segment parameter where it leaves cell index `k` along one axis (infinite when it
/// does not move along it).
fn crossing(k: usize, p0: f32, d: f32) -> f32 {
    if d > 0.0 {
        (k as f32 + 1.0 - p0) / d
    } else if d < 0.0 {
        (k as f32 - p0) / d
    } else {
        f32::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use crate::{testhouse, NavConfig, NavGrid};
    use glam::Vec3;
    use sasra_scene::Rng;

    /// Dense sampling along the segment: the reference for the fast walk.
    fn sampled(grid: &NavGrid, a: Vec3, b: Vec3) -> bool {
        let n = ((b - a).length() / 0.001).ceil() as usize + 1;
        (0..=n).all(|k| grid.is_navigable(a.lerp(b, k as f32 / n as f32)))
    }

    #[test]
    fn agrees_with_dense_sampling() {
        let grid = NavGrid::from_house(&testhouse::five_rooms(), &NavConfig::default()).unwrap();
        let mut rng = Rng::new(5);
        let (mut agree, mut total) = (0, 0);
        for _ in 0..2000 {
            let a = grid.sample_navigable(&mut rng);
            let b = grid.sample_navigable(&mut rng);
            let fast = grid.line_of_sight(a, b);
            let slow = sampled(&grid, a, b);
            // Either may miss a corner sliver thinner than its step; nothing else.
            agree += usize::from(fast == slow);
            total += 1;
        }
        assert!(agree as f32 > 0.995 * total as f32, "{agree} of {total}");
    }
}
