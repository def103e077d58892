//! The navigable space straight from a procedural house's solids: every solid is an
//! axis-aligned box, so its footprint is rasterised exactly (a cell is covered when its centre
//! is inside the box's footprint).

use super::build::{check_size, Occupancy};
use super::NavGrid;
use crate::cells::GridGeom;
use crate::{NavConfig, NavError};
use sasra_scene::{Aabb, Class, House};

impl NavGrid {
    /// The navigable space of a house: floor is the union of the tops of its FLOOR solids at
    /// y = 0 (within the step height), and a solid is in the way when it reaches into the slab
    /// between the step height and the agent height.
    ///
    /// ```
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(4.0, 3.0), &NavConfig::default()).unwrap();
    /// // The agent's centre keeps 0.1 m from the walls: (4 - 0.2) x (3 - 0.2) m, to a cell.
    /// assert!((grid.navigable_area_m2() - 3.8 * 2.8).abs() < 0.4);
    /// ```
    pub fn from_house(house: &House, cfg: &NavConfig) -> Result<NavGrid, NavError> {
        cfg.validate()?;
        let floor_y_m = 0.0;
        let floors: Vec<&Aabb> = house
            .solids
            .iter()
            .filter(|s| {
                s.class == Class::FLOOR && (s.aabb.max.y - floor_y_m).abs() <= cfg.step_height_m
            })
            .map(|s| &s.aabb)
            .collect();
        let bounds = footprint_bounds(&floors).ok_or(NavError::NoFloor)?;
        let geom = GridGeom::covering(bounds, cfg.cell_size_m, cfg.margin_cells);
        check_size(&geom, cfg)?;
        let mut occ = Occupancy::empty(geom, floor_y_m);
        for b in &floors {
            fill_centers(&geom, b, &mut occ.floor);
        }
        let (lo, hi) = (
            floor_y_m + cfg.step_height_m,
            floor_y_m + cfg.agent_height_m,
        );
        for s in house
            .solids
            .iter()
            .filter(|s| s.aabb.min.y < hi && s.aabb.max.y > lo)
        {
            fill_centers(&geom, &s.aabb, &mut occ.blocked);
        }
        NavGrid::from_occupancy(occ, cfg)
    }
}

/// `[x0, z0, x1, z1]` around the boxes, `None` when there are none or they are not finite.
fn footprint_bounds(boxes: &[&Aabb]) -> Option<[f32; 4]> {
    let mut b = [
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    ];
    for a in boxes {
        b = [
            b[0].min(a.min.x),
            b[1].min(a.min.z),
            b[2].max(a.max.x),
            b[3].max(a.max.z),
        ];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}

/// Sets every cell whose centre lies in the box's footprint.
fn fill_centers(geom: &GridGeom, b: &Aabb, cells: &mut [bool]) {
    let cols = geom.centers_between_x(b.min.x, b.max.x);
    for j in geom.centers_between_z(b.min.z, b.max.z) {
        cells[j * geom.nx + cols.start..j * geom.nx + cols.end].fill(true);
    }
}
