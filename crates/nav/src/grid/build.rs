//! From floor and obstacle rasters to the navigable space: erosion by the agent radius with an
//! exact distance transform, then the largest island.

use super::{CellKind, NavGrid};
use crate::cells::GridGeom;
use crate::edt::{nearest_sites, NO_SITE};
use crate::{NavConfig, NavError};
use std::collections::VecDeque;

/// What a builder rasterised: which cells have floor and which have something in the way.
#[derive(Debug)]
pub(crate) struct Occupancy {
    pub geom: GridGeom,
    pub floor_y_m: f32,
    pub floor: Vec<bool>,
    pub blocked: Vec<bool>,
}

impl Occupancy {
    /// An occupancy with no floor and nothing in the way.
    pub fn empty(geom: GridGeom, floor_y_m: f32) -> Occupancy {
        Occupancy {
            geom,
            floor_y_m,
            floor: vec![false; geom.len()],
            blocked: vec![false; geom.len()],
        }
    }
}

/// Refuses grids over the configured size before anything is allocated.
pub(crate) fn check_size(geom: &GridGeom, cfg: &NavConfig) -> Result<(), NavError> {
    match geom.nx.checked_mul(geom.nz) {
        Some(n) if n <= cfg.max_cells => Ok(()),
        _ => Err(NavError::GridTooLarge {
            nx: geom.nx,
            nz: geom.nz,
            max_cells: cfg.max_cells,
        }),
    }
}

impl NavGrid {
    /// Erodes the free cells by the agent radius, keeps the largest island and precomputes
    /// the distance transforms the queries use.
    pub(crate) fn from_occupancy(occ: Occupancy, cfg: &NavConfig) -> Result<NavGrid, NavError> {
        let geom = occ.geom;
        let not_free: Vec<bool> = occ
            .floor
            .iter()
            .zip(&occ.blocked)
            .map(|(f, b)| !f || *b)
            .collect();
        let obstacles = nearest_sites(geom.nx, geom.nz, &not_free);
        let clear = clear_cells(&geom, &not_free, &obstacles.site, cfg.agent_radius_m);
        let (island, main_island) = label_islands(geom.nx, geom.nz, &clear);
        if main_island == 0 {
            return Err(NavError::EmptyNavigableSpace {
                agent_radius_m: cfg.agent_radius_m,
                cell_size_m: cfg.cell_size_m,
            });
        }
        let nav: Vec<bool> = island.iter().map(|l| *l == main_island).collect();
        let off_nav: Vec<bool> = nav.iter().map(|n| !n).collect();
        let edge = nearest_sites(geom.nx, geom.nz, &off_nav);
        let to_nav = nearest_sites(geom.nx, geom.nz, &nav);
        Ok(NavGrid {
            kind: cell_kinds(&occ, &clear, &nav),
            navigable_cells: (0..nav.len() as u32).filter(|i| nav[*i as usize]).collect(),
            edge_cells: edge.dist2_cells.iter().map(|d2| d2.sqrt()).collect(),
            geom,
            floor_y_m: occ.floor_y_m,
            config: cfg.clone(),
            island,
            main_island,
            nav,
            nearest_obstacle: obstacles.site,
            nearest_edge: edge.site,
            nearest_navigable: to_nav.site,
        })
    }
}

/// Free cells whose centre is at least `radius` from the square of every cell that is not
/// free (the nearest one found by centre distance).
fn clear_cells(geom: &GridGeom, not_free: &[bool], nearest: &[u32], radius_m: f32) -> Vec<bool> {
    (0..geom.len())
        .map(|idx| {
            if not_free[idx] {
                return false;
            }
            if nearest[idx] == NO_SITE {
                return true;
            }
            let (x, z) = geom.center(idx);
            // The tolerance keeps exactly-at-the-radius cells from flipping with rounding.
            geom.distance_to_cell(x, z, nearest[idx] as usize) >= radius_m - 1e-5
        })
        .collect()
}

/// 4-connected islands of `clear` cells labelled 1.. in scan order, and the label of the
/// largest (the first in scan order among equals); 0 when there is none. 4-connectivity
/// keeps every island passable by a body moving continuously through cell sides.
fn label_islands(nx: usize, nz: usize, clear: &[bool]) -> (Vec<u32>, u32) {
    let mut label = vec![0u32; nx * nz];
    let (mut next, mut best, mut best_size) = (0u32, 0u32, 0usize);
    let mut queue = VecDeque::new();
    for seed in 0..nx * nz {
        if !clear[seed] || label[seed] != 0 {
            continue;
        }
        next += 1;
        label[seed] = next;
        queue.push_back(seed);
        let mut size = 0;
        while let Some(c) = queue.pop_front() {
            size += 1;
            for n in side_neighbours(c, nx, nz).into_iter().flatten() {
                if clear[n] && label[n] == 0 {
                    label[n] = next;
                    queue.push_back(n);
                }
            }
        }
        if size > best_size {
            (best, best_size) = (next, size);
        }
    }
    (label, best)
}

/// The four side neighbours of cell `c` (west, east, north, south), `None` off the grid.
pub(crate) fn side_neighbours(c: usize, nx: usize, nz: usize) -> [Option<usize>; 4] {
    let (i, j) = (c % nx, c / nx);
    [
        (i > 0).then(|| c - 1),
        (i + 1 < nx).then(|| c + 1),
        (j > 0).then(|| c - nx),
        (j + 1 < nz).then(|| c + nx),
    ]
}

fn cell_kinds(occ: &Occupancy, clear: &[bool], nav: &[bool]) -> Vec<CellKind> {
    (0..clear.len())
        .map(|i| match () {
            _ if nav[i] => CellKind::Navigable,
            _ if clear[i] => CellKind::OtherIsland,
            _ if !occ.floor[i] => CellKind::NoFloor,
            _ if occ.blocked[i] => CellKind::Blocked,
            _ => CellKind::TooClose,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn occupancy(rows: &[&str]) -> Occupancy {
        let geom = GridGeom {
            origin_x_m: 0.0,
            origin_z_m: 0.0,
            cell_size_m: 0.1,
            nx: rows[0].len(),
            nz: rows.len(),
        };
        let mut occ = Occupancy::empty(geom, 0.0);
        for (j, r) in rows.iter().enumerate() {
            for (i, ch) in r.chars().enumerate() {
                occ.floor[j * geom.nx + i] = ch != ' ';
                occ.blocked[j * geom.nx + i] = ch == '#';
            }
        }
        occ
    }

    #[test]
    fn erosion_and_islands() {
        // Two rooms; the right one is larger. A radius of one cell keeps the cells that do not
        // touch a non-free cell, side or corner: 2 x 2 on the left, 3 x 3 on the right.
        let occ = occupancy(&[
            "            ",
            " .... ..... ",
            " .... ..... ",
            " .... ..... ",
            " .... ..... ",
            "      ..... ",
            "            ",
        ]);
        let cfg = NavConfig {
            cell_size_m: 0.1,
            agent_radius_m: 0.1,
            ..NavConfig::default()
        };
        let grid = NavGrid::from_occupancy(occ, &cfg).unwrap();
        assert_eq!(grid.island_count(), 2);
        assert_eq!(grid.navigable_cell_count(), 9);
        assert!(grid.is_navigable(glam::Vec3::new(0.85, 0.0, 0.35)));
        assert!(!grid.is_navigable(glam::Vec3::new(0.25, 0.0, 0.25)));
        assert_eq!(
            grid.cell_kind(glam::Vec3::new(0.25, 0.0, 0.25)),
            CellKind::OtherIsland
        );
        assert_eq!(
            grid.cell_kind(glam::Vec3::new(0.15, 0.0, 0.15)),
            CellKind::TooClose
        );
    }

    #[test]
    fn nothing_clear_is_an_error() {
        let occ = occupancy(&["   ", " . ", "   "]);
        let cfg = NavConfig {
            cell_size_m: 0.1,
            ..NavConfig::default()
        };
        assert!(matches!(
            NavGrid::from_occupancy(occ, &cfg),
            Err(NavError::EmptyNavigableSpace { .. })
        ));
    }
}
