//! The navigable space of an imported mesh: find the dominant floor level, mark floor cells
//! from upward-facing triangles near it (by cell-centre sampling, as floors are areas) and
//! obstacle cells from every triangle part between step and agent height (clipped to that slab
//! and rasterised conservatively, since walls seen from above are lines).

use super::build::{check_size, Occupancy};
use super::NavGrid;
use crate::cells::GridGeom;
use crate::{NavConfig, NavError};
use glam::Vec3;
use sasra_scene::{Mesh, Triangle};
use std::collections::BTreeMap;

impl NavGrid {
    /// The navigable space of a scene: from the generator's solids when it is a procedural
    /// house (exact), from its triangles otherwise.
    pub fn from_scene(scene: &sasra_scene::Scene, cfg: &NavConfig) -> Result<NavGrid, NavError> {
        match &scene.house {
            Some(house) => NavGrid::from_house(house, cfg),
            None => NavGrid::from_mesh(&scene.mesh, cfg),
        }
    }

    /// The navigable space of a labelled mesh (y up, metres, front faces counter-clockwise).
    /// The floor level is the lowest height holding at least half as much upward-facing area
    /// as the most common height, so a ceiling slab's top or a large table does not win.
    /// Level faces at the floor level that face down (wound the other way, as scans and
    /// exporters often leave some) are turned and count as floor; a mesh whose level faces
    /// all face down is an error that says so ([`NavError::FloorFacesDown`]).
    ///
    /// ```
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let house = testhouse::open_room(4.0, 3.0);
    /// let grid = NavGrid::from_mesh(&house.mesh(), &NavConfig::default()).unwrap();
    /// assert_eq!(grid.floor_y_m(), 0.0);
    /// assert!((grid.navigable_area_m2() - 3.8 * 2.8).abs() < 0.6);
    /// ```
    pub fn from_mesh(mesh: &Mesh, cfg: &NavConfig) -> Result<NavGrid, NavError> {
        cfg.validate()?;
        let min_up = cfg.max_slope_deg.to_radians().cos();
        let step = cfg.step_height_m;
        let Some(level) = floor_level(mesh, min_up, step) else {
            return Err(facing_down(mesh, min_up).unwrap_or(NavError::NoFloor));
        };
        let floors: Vec<&Triangle> = mesh
            .triangles
            .iter()
            .filter(|t| {
                (is_walkable(t, min_up) || faces_down(t, min_up))
                    && overlaps_y(t, level - step, level + step)
            })
            .collect();
        let bounds = xz_bounds(&floors).ok_or(NavError::NoFloor)?;
        let geom = GridGeom::covering(bounds, cfg.cell_size_m, cfg.margin_cells);
        check_size(&geom, cfg)?;
        let mut occ = Occupancy::empty(geom, level);
        for t in &floors {
            mark_floor(&geom, t, level, step, &mut occ.floor);
        }
        let (lo, hi) = (level + step, level + cfg.agent_height_m);
        for t in &mesh.triangles {
            mark_obstacle(&geom, t, lo, hi, &mut occ.blocked);
        }
        NavGrid::from_occupancy(occ, cfg)
    }
}

/// An upward-facing triangle no steeper than the walkable slope, with finite vertices.
fn is_walkable(t: &Triangle, min_up: f32) -> bool {
    let n = t.normal();
    let len = n.length();
    len > 0.0 && len.is_finite() && n.y >= min_up * len
}

/// A level face (within the walkable slope) that faces down.
fn faces_down(t: &Triangle, min_up: f32) -> bool {
    let n = t.normal();
    let len = n.length();
    len > 0.0 && len.is_finite() && -n.y >= min_up * len
}

/// The error for a mesh without an upward-facing floor whose level faces face down, if it has
/// any.
fn facing_down(mesh: &Mesh, min_up: f32) -> Option<NavError> {
    let down: Vec<&Triangle> = mesh
        .triangles
        .iter()
        .filter(|t| faces_down(t, min_up))
        .collect();
    let area: f64 = down.iter().map(|t| 0.5 * t.normal().length() as f64).sum();
    (!down.is_empty()).then(|| NavError::FloorFacesDown {
        triangles: down.len(),
        area_m2: (area * 100.0).round() / 100.0,
    })
}

fn overlaps_y(t: &Triangle, lo: f32, hi: f32) -> bool {
    let (a, b) = y_range(t);
    b >= lo && a <= hi
}

fn y_range(t: &Triangle) -> (f32, f32) {
    let ys = t.v.map(|v| v.y);
    (ys[0].min(ys[1]).min(ys[2]), ys[0].max(ys[1]).max(ys[2]))
}

/// The dominant floor height: histogram walkable area by height in bins of half a step,
/// take the lowest bin with at least half the largest bin's area, then the area-weighted
/// median height near it (robust to rugs and scan noise).
fn floor_level(mesh: &Mesh, min_up: f32, step_m: f32) -> Option<f32> {
    let bin = (0.5 * step_m).max(1e-3);
    let samples: Vec<(f32, f64)> = mesh
        .triangles
        .iter()
        .filter(|t| is_walkable(t, min_up))
        .map(|t| {
            (
                (t.v[0].y + t.v[1].y + t.v[2].y) / 3.0,
                0.5 * t.normal().length() as f64,
            )
        })
        .filter(|(y, a)| y.is_finite() && a.is_finite())
        .collect();
    let mut hist: BTreeMap<i64, f64> = BTreeMap::new();
    for (y, a) in &samples {
        *hist.entry((y / bin).floor() as i64).or_default() += a;
    }
    let max_area = hist.values().copied().fold(0.0, f64::max);
    let (&b, _) = hist.iter().find(|(_, a)| **a >= 0.5 * max_area)?;
    let (lo, hi) = ((b - 1) as f32 * bin, (b + 2) as f32 * bin);
    let mut near: Vec<(f32, f64)> = samples
        .into_iter()
        .filter(|(y, _)| *y >= lo && *y < hi)
        .collect();
    near.sort_by(|p, q| p.0.total_cmp(&q.0));
    weighted_median(&near)
}

fn weighted_median(sorted: &[(f32, f64)]) -> Option<f32> {
    let total: f64 = sorted.iter().map(|(_, a)| a).sum();
    let mut acc = 0.0;
    for (y, a) in sorted {
        acc += a;
        if acc >= 0.5 * total {
            return Some(*y);
        }
    }
    sorted.last().map(|(y, _)| *y)
}

fn xz_bounds(tris: &[&Triangle]) -> Option<[f32; 4]> {
    let mut b = [
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    ];
    for v in tris.iter().flat_map(|t| t.v) {
        b = [b[0].min(v.x), b[1].min(v.z), b[2].max(v.x), b[3].max(v.z)];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}

/// Marks the cells whose centre lies in the triangle's footprint where the triangle's height
/// there is within `step` of the level.
fn mark_floor(geom: &GridGeom, t: &Triangle, level: f32, step: f32, cells: &mut [bool]) {
    let [a, b, c] = t.v;
    let area2 = cross2(a, b, c);
    if area2 == 0.0 || !area2.is_finite() {
        return;
    }
    let tol = -1e-6 * area2.abs();
    let cols = geom.centers_between_x(a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
    for j in geom.centers_between_z(a.z.min(b.z).min(c.z), a.z.max(b.z).max(c.z)) {
        for i in cols.clone() {
            let (x, z) = geom.center_ij(i, j);
            let p = Vec3::new(x, 0.0, z);
            let w = [cross2(b, c, p), cross2(c, a, p), cross2(a, b, p)].map(|w| w * area2.signum());
            if w.iter().all(|w| *w >= tol) {
                let y = (w[0] * a.y + w[1] * b.y + w[2] * c.y) / area2.abs();
                if (y - level).abs() <= step {
                    cells[j * geom.nx + i] = true;
                }
            }
        }
    }
}

/// Twice the signed area of the triangle's projection on the x-z plane.
fn cross2(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    (b.x - a.x) * (c.z - a.z) - (b.z - a.z) * (c.x - a.x)
}

/// A convex polygon of at most 8 vertices (a triangle clipped by two planes has at most 5).
#[derive(Clone, Copy)]
struct Poly {
    pts: [Vec3; 8],
    n: usize,
}

impl Poly {
    fn points(&self) -> &[Vec3] {
        &self.pts[..self.n]
    }

    /// Keeps the part where `key(p) >= bound` (Sutherland-Hodgman against one plane).
    fn clip(&self, key: impl Fn(Vec3) -> f32, bound: f32) -> Poly {
        let mut out = Poly {
            pts: [Vec3::ZERO; 8],
            n: 0,
        };
        let pts = self.points();
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let (dp, dq) = (key(p) - bound, key(q) - bound);
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                out.push(p + (q - p) * (dp / (dp - dq)));
            }
        }
        out
    }

    fn push(&mut self, p: Vec3) {
        if self.n < self.pts.len() {
            self.pts[self.n] = p;
            self.n += 1;
        }
    }
}

/// Marks every cell holding a point of the triangle's part with `lo < y < hi`.
fn mark_obstacle(geom: &GridGeom, t: &Triangle, lo: f32, hi: f32, cells: &mut [bool]) {
    let (ymin, ymax) = y_range(t);
    if !(ymax > lo && ymin < hi) || t.v.iter().any(|v| !v.is_finite()) {
        return;
    }
    let mut tri = Poly {
        pts: [Vec3::ZERO; 8],
        n: 3,
    };
    tri.pts[..3].copy_from_slice(&t.v);
    let slab = tri.clip(|p| p.y, lo).clip(|p| -p.y, -hi);
    if slab.n == 0 {
        return;
    }
    let (z0, z1) = extent(slab.points(), |p| p.z);
    // The strip is widened a hair: a face lying on a row boundary must land in a row even
    // when `origin + j s` rounds past it, or a wall seen edge-on vanishes.
    let eps = 1e-3 * geom.cell_size_m;
    for j in geom.cells_touching_z(z0, z1) {
        let zj = geom.origin_z_m + j as f32 * geom.cell_size_m;
        let strip = slab
            .clip(|p| p.z, zj - eps)
            .clip(|p| -p.z, -(zj + geom.cell_size_m + eps));
        if strip.n == 0 {
            continue;
        }
        let (x0, x1) = extent(strip.points(), |p| p.x);
        let cols = geom.cells_touching_x(x0, x1);
        cells[j * geom.nx + cols.start..j * geom.nx + cols.end].fill(true);
    }
}

fn extent(pts: &[Vec3], key: impl Fn(Vec3) -> f32) -> (f32, f32) {
    pts.iter()
        .map(|p| key(*p))
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sasra_scene::{Aabb, BoxFaces, Class};

    #[test]
    fn floor_level_ignores_ceiling_and_rugs() {
        let mut m = Mesh::new();
        let slab = |m: &mut Mesh, y0: f32, y1: f32, ext: f32| {
            let b = Aabb::from_corners(Vec3::new(0.0, y0, 0.0), Vec3::new(ext, y1, ext));
            m.push_box(&b, BoxFaces::ALL, Class::FLOOR, 0, [0; 3]);
        };
        slab(&mut m, -0.1, 0.0, 10.0); // floor
        slab(&mut m, 2.7, 2.8, 10.0); // ceiling slab, same area
        slab(&mut m, 0.0, 0.02, 2.0); // rug
        assert_eq!(floor_level(&m, 0.7, 0.2), Some(0.0));
    }

    #[test]
    fn a_vertical_face_blocks_the_cells_it_crosses() {
        let geom = GridGeom {
            origin_x_m: 0.0,
            origin_z_m: 0.0,
            cell_size_m: 0.1,
            nx: 10,
            nz: 10,
        };
        let mut cells = vec![false; 100];
        let t = Triangle {
            v: [
                Vec3::new(0.25, 0.0, 0.15),
                Vec3::new(0.25, 0.0, 0.55),
                Vec3::new(0.25, 2.0, 0.55),
            ],
            class: Class::WALL,
            instance: 0,
            color: [0; 3],
        };
        mark_obstacle(&geom, &t, 0.2, 1.5, &mut cells);
        let marked: Vec<usize> = (0..100).filter(|i| cells[*i]).collect();
        // Above y = 0.2 the face spans z from 0.19 to 0.55: rows 1..=5 of column 2.
        assert_eq!(marked, vec![12, 22, 32, 42, 52]);
    }
}
