//! The navigable space: a 2D grid on one floor level, the cells where the agent's centre may be.
//!
//! A cell is free when there is floor under it and nothing in its column between the step
//! height and the agent's height; it is navigable when, moreover, its centre is at least the
//! agent radius from every cell that is not free, and it lies on the largest connected island.
//! Episodes live on that island, so every query here answers for it alone.

mod ascii;
mod build;
mod house;
mod los;
mod mesh;

use crate::cells::GridGeom;
use crate::NavConfig;
use glam::Vec3;
use sasra_scene::Rng;

pub(crate) use build::side_neighbours;

/// What a cell of the grid is, in the order the builder decides it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CellKind {
    /// No walkable surface near the floor level.
    NoFloor,
    /// Floor, but something occupies the column between step and agent height.
    Blocked,
    /// Free, but closer than the agent radius to an obstacle or the floor's edge.
    TooClose,
    /// Clear of obstacles but on an island other than the largest.
    OtherIsland,
    /// On the main island: the agent's centre may be here.
    Navigable,
}

/// Navigable space on one floor level as a grid on the x-z plane.
#[derive(Clone, Debug)]
pub struct NavGrid {
    geom: GridGeom,
    floor_y_m: f32,
    config: NavConfig,
    kind: Vec<CellKind>,
    /// Island label per cell (0 = not clear of obstacles); the main island is `main_island`.
    island: Vec<u32>,
    main_island: u32,
    nav: Vec<bool>,
    /// Per cell, the nearest cell that is not free (for clearance).
    nearest_obstacle: Vec<u32>,
    /// Per cell, the nearest cell that is not navigable (for the distance to the edge).
    nearest_edge: Vec<u32>,
    /// Per cell, the centre distance to the nearest non-navigable cell's centre, in cells
    /// (0 off the navigable space): the line-of-sight walk reads only this.
    edge_cells: Vec<f32>,
    /// Per cell, the nearest navigable cell (for snapping).
    nearest_navigable: Vec<u32>,
    navigable_cells: Vec<u32>,
}

impl NavGrid {
    /// Where the grid lies.
    pub fn geom(&self) -> &GridGeom {
        &self.geom
    }

    /// Height of the floor level the grid describes (m); every point it returns has this y.
    pub fn floor_y_m(&self) -> f32 {
        self.floor_y_m
    }

    /// The settings it was built with.
    pub fn config(&self) -> &NavConfig {
        &self.config
    }

    /// Number of navigable cells (main island).
    pub fn navigable_cell_count(&self) -> usize {
        self.navigable_cells.len()
    }

    /// Area of the main island (m^2).
    pub fn navigable_area_m2(&self) -> f32 {
        self.navigable_cells.len() as f32 * self.geom.cell_size_m * self.geom.cell_size_m
    }

    /// Number of islands clear of obstacles, the main one included.
    pub fn island_count(&self) -> usize {
        self.island.iter().copied().max().unwrap_or(0) as usize
    }

    /// The label of the main island (see [`NavGrid::island_of`]).
    pub fn main_island(&self) -> u32 {
        self.main_island
    }

    /// The kind of the cell holding `p` (`NoFloor` off the grid).
    pub fn cell_kind(&self, p: Vec3) -> CellKind {
        self.index_of(p)
            .map_or(CellKind::NoFloor, |idx| self.kind[idx])
    }

    /// The island label of the cell holding `p` (labels start at 1), if it is clear.
    pub fn island_of(&self, p: Vec3) -> Option<u32> {
        self.index_of(p)
            .map(|idx| self.island[idx])
            .filter(|l| *l != 0)
    }

    /// True when the cell holding `p` is on the main island; y is ignored.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(4.0, 3.0), &NavConfig::default()).unwrap();
    /// assert!(grid.is_navigable(Vec3::new(2.0, 0.0, 1.5)));
    /// assert!(!grid.is_navigable(Vec3::new(0.05, 0.0, 1.5))); // within the radius of the wall
    /// assert!(!grid.is_navigable(Vec3::new(f32::NAN, 0.0, 1.5)));
    /// ```
    #[inline]
    pub fn is_navigable(&self, p: Vec3) -> bool {
        self.is_navigable_xz(p.x, p.z)
    }

    #[inline]
    pub(crate) fn is_navigable_xz(&self, x: f32, z: f32) -> bool {
        self.geom.index_of(x, z).is_some_and(|idx| self.nav[idx])
    }

    #[inline]
    pub(crate) fn is_navigable_index(&self, idx: usize) -> bool {
        self.nav[idx]
    }

    /// Distance from `p` to the nearest obstacle or floor edge (m): to the square of the
    /// nearest cell that is not free, found by the exact distance transform of cell centres.
    /// 0 on a cell that is not free or off the grid.
    pub fn clearance_m(&self, p: Vec3) -> f32 {
        self.distance_to_nearest(p, &self.nearest_obstacle)
    }

    /// Distance from `p` to the edge of the navigable space (m): to the square of the nearest
    /// cell off the main island. This is what habitat-sim's `distance_to_closest_obstacle`
    /// measures on its navmesh (whose edge is already the agent radius from the walls). 0 off
    /// the navigable space.
    pub fn distance_to_edge_m(&self, p: Vec3) -> f32 {
        self.distance_to_nearest(p, &self.nearest_edge)
    }

    /// Distance from `p` to the nearest site of a distance transform: the closest of the sites
    /// nearest to the (up to) four cells whose centres surround `p`. One cell's site is only
    /// nearest to that cell's centre; its neighbours' sites cover the rest of the cell.
    fn distance_to_nearest(&self, p: Vec3, nearest: &[u32]) -> f32 {
        let Some(own) = self.index_of(p) else {
            return 0.0;
        };
        if nearest[own] == own as u32 {
            return 0.0;
        }
        self.surrounding_cells(p)
            .filter(|c| nearest[*c] != crate::edt::NO_SITE)
            .map(|c| self.geom.distance_to_cell(p.x, p.z, nearest[c] as usize))
            .fold(f32::INFINITY, f32::min)
    }

    /// The cells whose centres are the corners of the cell-sized square around `p` (fewer at
    /// the grid's edge); `p`'s own cell is one of them.
    pub(crate) fn surrounding_cells(&self, p: Vec3) -> impl Iterator<Item = usize> + '_ {
        let g = &self.geom;
        let fx = ((p.x - g.origin_x_m) / g.cell_size_m - 0.5).floor();
        let fz = ((p.z - g.origin_z_m) / g.cell_size_m - 0.5).floor();
        let (i0, j0) = (
            fx.max(-1.0).min(g.nx as f32) as isize,
            fz.max(-1.0).min(g.nz as f32) as isize,
        );
        (j0..j0 + 2)
            .flat_map(move |j| (i0..i0 + 2).map(move |i| (i, j)))
            .filter(|(i, j)| *i >= 0 && *j >= 0 && (*i as usize) < g.nx && (*j as usize) < g.nz)
            .map(|(i, j)| j as usize * g.nx + i as usize)
    }

    /// The navigable point nearest to `p` (found through the nearest navigable cell centre,
    /// then the nearest point of that cell), on the floor level; `p` itself, at floor level,
    /// when it is navigable. `None` for a non-finite `p`.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(4.0, 3.0), &NavConfig::default()).unwrap();
    /// let s = grid.snap(Vec3::new(-5.0, 1.0, 1.5)).unwrap();
    /// assert!(grid.is_navigable(s) && s.y == 0.0 && (s.x - 0.1).abs() < 1e-3);
    /// ```
    pub fn snap(&self, p: Vec3) -> Option<Vec3> {
        if !(p.x.is_finite() && p.z.is_finite()) {
            return None;
        }
        if self.is_navigable(p) {
            return Some(Vec3::new(p.x, self.floor_y_m, p.z));
        }
        let nearest = |cells: &mut dyn Iterator<Item = usize>| {
            cells
                .map(|c| (self.geom.distance_to_cell(p.x, p.z, c), c))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .map(|(_, c)| c)
        };
        let cell = match self.index_of(p) {
            Some(_) => nearest(
                &mut self
                    .surrounding_cells(p)
                    .map(|c| self.nearest_navigable[c] as usize),
            ),
            // Off the grid the transform says nothing; a scan is rare and still fast.
            None => nearest(&mut self.navigable_cells.iter().map(|c| *c as usize)),
        }?;
        Some(self.point_in_cell(cell, p.x, p.z))
    }

    /// The point of cell `idx` nearest to `(x, z)`, kept a hair inside so that it maps back
    /// to the same cell.
    pub(crate) fn point_in_cell(&self, idx: usize, x: f32, z: f32) -> Vec3 {
        let [x0, z0, x1, z1] = self.geom.rect(idx);
        let eps = INSET_M.min(0.25 * self.geom.cell_size_m);
        Vec3::new(
            x.clamp(x0 + eps, x1 - eps),
            self.floor_y_m,
            z.clamp(z0 + eps, z1 - eps),
        )
    }

    /// A navigable point drawn uniformly over the main island's cells (a uniform cell, then a
    /// uniform point inside it); the same stream gives the same points.
    pub fn sample_navigable(&self, rng: &mut Rng) -> Vec3 {
        let k = rng.range_usize(0, self.navigable_cells.len());
        let idx = self.navigable_cells[k] as usize;
        let [x0, z0, x1, z1] = self.geom.rect(idx);
        let (u, v) = (rng.next_f32(), rng.next_f32());
        self.point_in_cell(idx, x0 + u * (x1 - x0), z0 + v * (z1 - z0))
    }

    /// The navigable cells in index order.
    pub fn navigable_cells(&self) -> &[u32] {
        &self.navigable_cells
    }

    #[inline]
    pub(crate) fn index_of(&self, p: Vec3) -> Option<usize> {
        self.geom.index_of(p.x, p.z)
    }
}

/// How far inside a cell points placed on its boundary are moved (m), so that they belong to
/// that cell; habitat-sim nudges its step results by the same 0.1 mm.
pub(crate) const INSET_M: f32 = 1e-4;
