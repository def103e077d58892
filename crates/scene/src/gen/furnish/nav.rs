//! A coarse check that a room stays walkable as furniture goes in: on a 10 cm grid, the cells an
//! agent's centre may stand on (clear of walls and obstacles by its radius) must join every
//! doorway to every other and reach nearly all of the free floor, so nothing is walled off.

use crate::{Aabb, Rect};

/// Radius kept clear around an agent's centre; VLN-CE's agent is 0.18 m, rounded up.
const AGENT_RADIUS_M: f32 = 0.2;
const CELL_M: f32 = 0.1;
/// Heights an agent's body occupies: solids wholly above (lamps, wall cupboards) or below
/// (rugs) do not block it.
pub(super) const BODY_Y_M: (f32, f32) = (0.2, 1.5);
/// Share of the standable floor that must stay reachable from the first doorway.
const MIN_REACHABLE: f32 = 0.85;

/// True when, with `obstacles` in `rect`, every seed (a point just inside each doorway) is
/// standable, all seeds are joined, and they reach `MIN_REACHABLE` of the standable cells.
pub(super) fn walkable<'a>(
    rect: &Rect,
    obstacles: impl Iterator<Item = &'a Aabb>,
    seeds: &[(f32, f32)],
) -> bool {
    let grid = Grid::new(rect, obstacles);
    let Some(seed_cells) = seeds
        .iter()
        .map(|&(x, z)| grid.cell(x, z))
        .collect::<Option<Vec<usize>>>()
    else {
        return false;
    };
    let Some(&first) = seed_cells.first() else {
        return true;
    };
    let reached = grid.flood(first);
    let free = grid.blocked.iter().filter(|b| !**b).count();
    let count = reached.iter().filter(|r| **r).count();
    seed_cells.iter().all(|&c| reached[c]) && count as f32 >= MIN_REACHABLE * free as f32
}

struct Grid {
    x0: f32,
    z0: f32,
    nx: usize,
    nz: usize,
    blocked: Vec<bool>,
}

impl Grid {
    fn new<'a>(rect: &Rect, obstacles: impl Iterator<Item = &'a Aabb>) -> Grid {
        let nx = (rect.width() / CELL_M).floor().max(0.0) as usize;
        let nz = (rect.depth() / CELL_M).floor().max(0.0) as usize;
        let mut grid = Grid {
            x0: rect.x0,
            z0: rect.z0,
            nx,
            nz,
            blocked: vec![false; nx * nz],
        };
        let r = AGENT_RADIUS_M;
        for j in 0..nz {
            for i in 0..nx {
                let (x, z) = grid.centre(i, j);
                grid.blocked[j * nx + i] =
                    x - rect.x0 < r || rect.x1 - x < r || z - rect.z0 < r || rect.z1 - z < r;
            }
        }
        for b in obstacles {
            grid.block(b.min.x - r, b.max.x + r, b.min.z - r, b.max.z + r);
        }
        grid
    }

    fn centre(&self, i: usize, j: usize) -> (f32, f32) {
        (
            self.x0 + (i as f32 + 0.5) * CELL_M,
            self.z0 + (j as f32 + 0.5) * CELL_M,
        )
    }

    /// Blocks the cells whose centres lie in `x0..x1` by `z0..z1`.
    fn block(&mut self, x0: f32, x1: f32, z0: f32, z1: f32) {
        let span = |lo: f32, hi: f32, origin: f32, n: usize| {
            let first = ((lo - origin) / CELL_M - 0.5).ceil().max(0.0) as usize;
            let end = (((hi - origin) / CELL_M - 0.5).floor() + 1.0).max(0.0) as usize;
            first..end.min(n)
        };
        for j in span(z0, z1, self.z0, self.nz) {
            for i in span(x0, x1, self.x0, self.nx) {
                self.blocked[j * self.nx + i] = true;
            }
        }
    }

    /// The standable cell holding `(x, z)`.
    fn cell(&self, x: f32, z: f32) -> Option<usize> {
        let i = ((x - self.x0) / CELL_M).floor();
        let j = ((z - self.z0) / CELL_M).floor();
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.nz {
            return None;
        }
        let c = j as usize * self.nx + i as usize;
        (!self.blocked[c]).then_some(c)
    }

    /// The cells reachable from `start` by steps between edge-sharing standable cells.
    fn flood(&self, start: usize) -> Vec<bool> {
        let mut reached = vec![false; self.blocked.len()];
        let mut stack = vec![start];
        reached[start] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c % self.nx, c / self.nx);
            let neighbours = [
                (i > 0).then(|| c - 1),
                (i + 1 < self.nx).then(|| c + 1),
                (j > 0).then(|| c - self.nx),
                (j + 1 < self.nz).then(|| c + self.nx),
            ];
            for n in neighbours.into_iter().flatten() {
                if !self.blocked[n] && !reached[n] {
                    reached[n] = true;
                    stack.push(n);
                }
            }
        }
        reached
    }
}
