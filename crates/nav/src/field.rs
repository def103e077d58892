//! Geodesic distance to one goal over the navigable space, as an any-angle field.
//!
//! A Dijkstra over cell centres where each cell keeps an anchor, a point it sees on its
//! shortest path (the goal itself, or a cell centre at a corner), in the manner of Theta*
//! (Nash et al., 2007): a cell takes its neighbour's anchor when it sees it. In open space
//! every cell's anchor is the goal, so the field is exactly the Euclidean distance, in every
//! direction; behind corners paths bend at corner cells. An 8-connected metric would be up to
//! 8% off and bend the expert's headings.

use crate::cells::GridGeom;
use crate::NavGrid;
use glam::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Anchor of a cell the search never reached.
pub(crate) const NO_ANCHOR: u32 = u32::MAX;
/// The goal's entry in the anchor table.
pub(crate) const GOAL_ANCHOR: u32 = 0;

/// A point some shortest paths bend at (or end at: the goal): where it is, its geodesic
/// distance to the goal, and the next anchor on its own way there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Anchor {
    x: f32,
    z: f32,
    g: f32,
    next: u32,
}

/// A cell's anchor as the queries read it: where it is and its distance to the goal
/// (infinite when the cell was not reached).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Via {
    x: f32,
    z: f32,
    g: f32,
}

const UNREACHED: Via = Via {
    x: 0.0,
    z: 0.0,
    g: f32::INFINITY,
};

/// Geodesic distance to one goal from every point of the navigable space.
#[derive(Clone, Debug)]
pub struct DistanceField {
    geom: GridGeom,
    floor_y_m: f32,
    goal: Vec3,
    via: Vec<Via>,
    /// Per cell, its entry in `anchors`.
    anchor: Vec<u32>,
    anchors: Vec<Anchor>,
}

impl NavGrid {
    /// The geodesic distance field to `goal`, which is first snapped to the navigable space
    /// (as habitat-sim snaps path ends to its navmesh). A non-finite goal gives a field that is
    /// infinite everywhere.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(6.0, 4.0), &NavConfig::default()).unwrap();
    /// let field = grid.distance_field(Vec3::new(1.0, 0.0, 1.0));
    /// let d = field.distance(Vec3::new(4.0, 0.0, 3.0));
    /// assert!((d - 13f32.sqrt()).abs() < 1e-4);
    /// ```
    pub fn distance_field(&self, goal: Vec3) -> DistanceField {
        match self.snap(goal) {
            Some(goal) => Search::new(self, goal).run(),
            None => DistanceField {
                geom: *self.geom(),
                floor_y_m: self.floor_y_m(),
                goal,
                via: vec![UNREACHED; self.geom().len()],
                anchor: vec![NO_ANCHOR; self.geom().len()],
                anchors: Vec::new(),
            },
        }
    }
}

impl DistanceField {
    /// The goal the field was built for, snapped to the navigable space.
    pub fn goal(&self) -> Vec3 {
        self.goal
    }

    /// Geodesic distance from `p` to the goal (m): the smallest `anchor distance + |p -
    /// anchor|` over the (up to) four cells whose centres surround `p`, so it is continuous
    /// and exactly `|p - goal|` wherever the goal is in sight. Infinite when unreachable or off
    /// the grid; y is ignored.
    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        let g = &self.geom;
        let fx = (p.x - g.origin_x_m) / g.cell_size_m - 0.5;
        let fz = (p.z - g.origin_z_m) / g.cell_size_m - 0.5;
        if !(fx >= -1.0 && fz >= -1.0 && fx < g.nx as f32 && fz < g.nz as f32) {
            return f32::INFINITY;
        }
        let (i0, j0) = (fx.floor() as isize, fz.floor() as isize);
        let mut best = f32::INFINITY;
        for j in j0.max(0)..(j0 + 2).min(g.nz as isize) {
            for i in i0.max(0)..(i0 + 2).min(g.nx as isize) {
                let v = self.via[j as usize * g.nx + i as usize];
                let (dx, dz) = (p.x - v.x, p.z - v.z);
                best = best.min(v.g + (dx * dx + dz * dz).sqrt());
            }
        }
        best
    }

    /// Geodesic distance from the centre of cell `index` (infinite when not reached).
    pub fn cell_distance_m(&self, index: usize) -> f32 {
        let Some(v) = self.via.get(index) else {
            return f32::INFINITY;
        };
        let (x, z) = self.geom.center(index);
        v.g + ((x - v.x).powi(2) + (z - v.z).powi(2)).sqrt()
    }

    /// True when the goal can be reached from `p`.
    pub fn is_reachable(&self, p: Vec3) -> bool {
        self.distance(p).is_finite()
    }

    pub(crate) fn geom(&self) -> &GridGeom {
        &self.geom
    }

    pub(crate) fn floor_y_m(&self) -> f32 {
        self.floor_y_m
    }

    /// The anchor of cell `index` and the geodesic distance from `p` through it.
    pub(crate) fn anchor_via(&self, index: usize, p: Vec3) -> (u32, f32) {
        let v = self.via[index];
        let d = v.g + ((p.x - v.x).powi(2) + (p.z - v.z).powi(2)).sqrt();
        (self.anchor[index], d)
    }

    /// Where anchor `a` lies, on the floor.
    pub(crate) fn anchor_point(&self, a: u32) -> Vec3 {
        let k = &self.anchors[a as usize];
        Vec3::new(k.x, self.floor_y_m, k.z)
    }

    /// The anchor after `a` on its way to the goal (`NO_ANCHOR` after the goal).
    pub(crate) fn next_anchor(&self, a: u32) -> u32 {
        self.anchors.get(a as usize).map_or(NO_ANCHOR, |k| k.next)
    }

    /// Number of anchors the search made (the goal, bend vertices and cell centres).
    pub fn anchor_count(&self) -> usize {
        self.anchors.len()
    }
}

/// Euclidean distance between `(ax, az)` and `(bx, bz)`; `f32::hypot` guards against an
/// overflow that house-sized coordinates never reach, and costs a tenth of a field build.
#[inline]
fn dist(ax: f32, az: f32, bx: f32, bz: f32) -> f32 {
    ((ax - bx) * (ax - bx) + (az - bz) * (az - bz)).sqrt()
}

/// A heap entry ordered so that `BinaryHeap` pops the smallest distance, then the smallest
/// index (deterministic ties).
#[derive(Clone, Copy, Debug)]
struct Open {
    g: f32,
    idx: u32,
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.g.total_cmp(&self.g).then(other.idx.cmp(&self.idx))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Open {}

/// The any-angle Dijkstra in progress.
struct Search<'a> {
    grid: &'a NavGrid,
    goal: Vec3,
    g: Vec<f32>,
    anchor: Vec<u32>,
    closed: Vec<bool>,
    open: BinaryHeap<Open>,
    anchors: Vec<Anchor>,
    /// Per cell, its entry in `anchors` once some cell bends at its centre.
    center_anchor: Vec<u32>,
}

/// The eight neighbour offsets `(di, dj)`; diagonals last.
const NEIGHBOURS: [(isize, isize); 8] = [
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

/// How far a bend vertex is moved off the grid corner into free space (m), so that segments
/// leaving it along the obstacle's sides are in sight.
const VERTEX_NUDGE_M: f32 = 1e-3;

impl<'a> Search<'a> {
    fn new(grid: &'a NavGrid, goal: Vec3) -> Search<'a> {
        let n = grid.geom().len();
        let mut s = Search {
            grid,
            goal,
            g: vec![f32::INFINITY; n],
            anchor: vec![NO_ANCHOR; n],
            closed: vec![false; n],
            open: BinaryHeap::new(),
            anchors: vec![Anchor {
                x: goal.x,
                z: goal.z,
                g: 0.0,
                next: NO_ANCHOR,
            }],
            center_anchor: vec![NO_ANCHOR; n],
        };
        if let Some(idx) = grid.index_of(goal) {
            let (x, z) = grid.geom().center(idx);
            s.set(idx, dist(x, z, goal.x, goal.z), GOAL_ANCHOR);
        }
        s
    }

    fn set(&mut self, idx: usize, g: f32, anchor: u32) {
        self.g[idx] = g;
        self.anchor[idx] = anchor;
        self.open.push(Open { g, idx: idx as u32 });
    }

    fn run(mut self) -> DistanceField {
        while let Some(Open { g, idx }) = self.open.pop() {
            let c = idx as usize;
            if self.closed[c] || g > self.g[c] {
                continue;
            }
            self.closed[c] = true;
            self.expand(c);
        }
        self.finish()
    }

    /// Relaxes the open neighbours of `c`: through `c`'s anchor when they see it; else
    /// through a bend at one of `c`'s corners that is a reflex vertex of the navigable space
    /// (where shortest paths round obstacles), or at `c`'s centre. Diagonal moves need both
    /// side cells, so no corner is cut.
    fn expand(&mut self, c: usize) {
        let geom = *self.grid.geom();
        let a = self.anchors[self.anchor[c] as usize];
        let (ci, cj) = geom.coords(c);
        for (di, dj) in NEIGHBOURS {
            let (ni, nj) = (ci as isize + di, cj as isize + dj);
            if ni < 0 || nj < 0 || ni >= geom.nx as isize || nj >= geom.nz as isize {
                continue;
            }
            let n = nj as usize * geom.nx + ni as usize;
            if self.closed[n] || !self.grid.is_navigable_index(n) {
                continue;
            }
            let diagonal = di != 0 && dj != 0;
            if diagonal && !self.sides_open(c, di, dj) {
                continue;
            }
            let (x, z) = geom.center(n);
            let via_anchor = a.g + dist(x, z, a.x, a.z);
            if via_anchor >= self.g[n] {
                continue;
            }
            if self.grid.segment_clear(a.x, a.z, x, z) {
                self.set(n, via_anchor, self.anchor[c]);
            } else {
                self.bend(c, n, a);
            }
        }
    }

    /// Reaches `n`, which does not see `c`'s anchor `a`, through the best bend next to `c`:
    /// a reflex corner of `c` (its own parent the best anchor of the cells around it, which
    /// lets bends chain along a staircase), or `c`'s centre.
    fn bend(&mut self, c: usize, n: usize, a: Anchor) {
        let geom = *self.grid.geom();
        let (x, z) = geom.center(n);
        let (cx, cz) = geom.center(c);
        let mut best = (self.g[c] + dist(x, z, cx, cz), None);
        for (vx, vz, around) in self.reflex_corners(c) {
            let Some((gv, parent)) = self.vertex_parent(vx, vz, a, self.anchor[c], &around) else {
                continue;
            };
            let total = gv + dist(x, z, vx, vz);
            if total < best.0 && self.grid.segment_clear(vx, vz, x, z) {
                best = (total, Some((vx, vz, gv, parent)));
            }
        }
        if best.0 >= self.g[n] {
            return;
        }
        let entry = match best.1 {
            Some((vx, vz, gv, parent)) => self.push_anchor(vx, vz, gv, parent),
            None => self.center_entry(c),
        };
        self.set(n, best.0, entry);
    }

    /// The best anchor for vertex `(vx, vz)` among `a` (entry `a_id`) and the anchors of the
    /// closed cells `around` it that see it: its distance to the goal and that anchor.
    fn vertex_parent(
        &self,
        vx: f32,
        vz: f32,
        a: Anchor,
        a_id: u32,
        around: &[usize],
    ) -> Option<(f32, u32)> {
        let mut ids: Vec<u32> = vec![a_id];
        for &k in around {
            let id = self.anchor[k];
            if self.closed[k] && id != NO_ANCHOR && !ids.contains(&id) {
                ids.push(id);
            }
        }
        let mut by_total: Vec<(f32, u32)> = ids
            .into_iter()
            .map(|id| {
                let p = if id == a_id {
                    a
                } else {
                    self.anchors[id as usize]
                };
                (p.g + dist(vx, vz, p.x, p.z), id)
            })
            .collect();
        by_total.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
        by_total.into_iter().find(|(_, id)| {
            let p = self.anchors[*id as usize];
            self.grid.segment_clear(p.x, p.z, vx, vz)
        })
    }

    fn push_anchor(&mut self, x: f32, z: f32, g: f32, next: u32) -> u32 {
        self.anchors.push(Anchor { x, z, g, next });
        (self.anchors.len() - 1) as u32
    }

    /// The anchor entry of `c`'s centre (closed, so its distance is final).
    fn center_entry(&mut self, c: usize) -> u32 {
        if self.center_anchor[c] == NO_ANCHOR {
            let (x, z) = self.grid.geom().center(c);
            self.center_anchor[c] = self.push_anchor(x, z, self.g[c], self.anchor[c]);
        }
        self.center_anchor[c]
    }

    /// The corners of cell `c` around which exactly one of the four cells is not navigable,
    /// each moved a hair away from that cell, with the navigable cells around it.
    fn reflex_corners(&self, c: usize) -> Vec<(f32, f32, Vec<usize>)> {
        let geom = *self.grid.geom();
        let (ci, cj) = geom.coords(c);
        let [x0, z0, _, _] = geom.rect(c);
        let s = geom.cell_size_m;
        let mut out = Vec::new();
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (vi, vj) = (ci + di, cj + dj);
            let (mut missing, mut around) = (Vec::new(), Vec::new());
            for (oi, oj) in [(0usize, 0usize), (1, 0), (0, 1), (1, 1)] {
                let (i, j) = ((vi + oi) as isize - 1, (vj + oj) as isize - 1);
                let inside = i >= 0 && j >= 0 && (i as usize) < geom.nx && (j as usize) < geom.nz;
                let k = if inside {
                    Some(j as usize * geom.nx + i as usize)
                } else {
                    None
                };
                match k.filter(|k| self.grid.is_navigable_index(*k)) {
                    Some(k) => around.push(k),
                    None => missing.push((oi as f32 - 0.5, oj as f32 - 0.5)),
                }
            }
            if let [(mx, mz)] = missing[..] {
                let (vx, vz) = (x0 + di as f32 * s, z0 + dj as f32 * s);
                let nudge = 2.0 * VERTEX_NUDGE_M;
                out.push((vx - mx * nudge, vz - mz * nudge, around));
            }
        }
        out
    }

    fn sides_open(&self, c: usize, di: isize, dj: isize) -> bool {
        let nx = self.grid.geom().nx as isize;
        let side_i = (c as isize + di) as usize;
        let side_j = (c as isize + dj * nx) as usize;
        self.grid.is_navigable_index(side_i) && self.grid.is_navigable_index(side_j)
    }

    fn finish(self) -> DistanceField {
        let via = self
            .anchor
            .iter()
            .map(|&a| match self.anchors.get(a as usize) {
                Some(k) => Via {
                    x: k.x,
                    z: k.z,
                    g: k.g,
                },
                None => UNREACHED,
            })
            .collect();
        DistanceField {
            geom: *self.grid.geom(),
            floor_y_m: self.grid.floor_y_m(),
            goal: self.goal,
            via,
            anchor: self.anchor,
            anchors: self.anchors,
        }
    }
}
