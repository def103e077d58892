//! Shortest paths as points: follow the field's anchors from the start to the goal, then pull
//! the string tight over navigable cells.

use crate::field::{GOAL_ANCHOR, NO_ANCHOR};
use crate::{DistanceField, NavGrid};
use glam::Vec3;

impl DistanceField {
    /// The shortest path from `start` (snapped to the navigable space) to the goal: start and
    /// goal included, every point on the floor, every segment in sight of the next. `None`
    /// when the goal cannot be reached.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::wall_room(), &NavConfig::default()).unwrap();
    /// let field = grid.distance_field(Vec3::new(5.0, 0.0, 1.0));
    /// let path = field.path_from(&grid, Vec3::new(1.0, 0.0, 1.0)).unwrap();
    /// assert_eq!(path.len(), 4); // around the inner wall's end: two bends
    /// ```
    pub fn path_from(&self, grid: &NavGrid, start: Vec3) -> Option<Vec<Vec3>> {
        let start = grid.snap(start)?;
        if !self.distance(start).is_finite() {
            return None;
        }
        let mut points = vec![start];
        let mut a = self.first_anchor(grid, start, &mut points)?;
        // Anchors strictly approach the goal, so the chain ends; the bound guards a bug.
        for _ in 0..=self.anchor_count() {
            points.push(self.anchor_point(a));
            if a == GOAL_ANCHOR {
                return Some(pull_string(grid, &points));
            }
            a = self.next_anchor(a);
            if a == NO_ANCHOR {
                return None;
            }
        }
        None
    }

    /// The first bend from `start`: the anchor of a surrounding cell that gives the smallest
    /// distance and is in sight; when none is, the centre of start's own cell, which is.
    fn first_anchor(&self, grid: &NavGrid, start: Vec3, points: &mut Vec<Vec3>) -> Option<u32> {
        let mut candidates = self.surrounding_anchors(start);
        candidates.sort_by(|p, q| p.1.total_cmp(&q.1).then(p.0.cmp(&q.0)));
        for (a, d) in &candidates {
            if d.is_finite() && grid.line_of_sight(start, self.anchor_point(*a)) {
                return Some(*a);
            }
        }
        let own = grid.index_of(start)?;
        let (x, z) = self.geom().center(own);
        points.push(Vec3::new(x, self.floor_y_m(), z));
        let (a, _) = self.anchor_via(own, start);
        (a != NO_ANCHOR).then_some(a)
    }

    fn surrounding_anchors(&self, p: Vec3) -> Vec<(u32, f32)> {
        let g = self.geom();
        let fx = ((p.x - g.origin_x_m) / g.cell_size_m - 0.5).floor() as isize;
        let fz = ((p.z - g.origin_z_m) / g.cell_size_m - 0.5).floor() as isize;
        let mut out = Vec::with_capacity(4);
        for j in fz.max(0)..(fz + 2).min(g.nz as isize) {
            for i in fx.max(0)..(fx + 2).min(g.nx as isize) {
                let (a, d) = self.anchor_via(j as usize * g.nx + i as usize, p);
                if a != NO_ANCHOR {
                    out.push((a, d));
                }
            }
        }
        out
    }
}

impl NavGrid {
    /// Geodesic distance from `a` to `b` (m; builds a field: use a `GeodesicCache` for many
    /// queries). Infinite when unreachable.
    pub fn geodesic_distance(&self, a: Vec3, b: Vec3) -> f32 {
        match self.snap(a) {
            Some(a) => self.distance_field(b).distance(a),
            None => f32::INFINITY,
        }
    }

    /// The shortest path from `start` to `goal` (builds a field; use a `GeodesicCache` or
    /// [`DistanceField::path_from`] for many queries).
    pub fn shortest_path(&self, start: Vec3, goal: Vec3) -> Option<Vec<Vec3>> {
        self.distance_field(goal).path_from(self, start)
    }
}

/// Drops every point the previous kept point sees past (greedy string pulling).
fn pull_string(grid: &NavGrid, points: &[Vec3]) -> Vec<Vec3> {
    let mut out = vec![points[0]];
    let mut i = 0;
    while i + 1 < points.len() {
        let mut j = points.len() - 1;
        while j > i + 1 && !grid.line_of_sight(points[i], points[j]) {
            j -= 1;
        }
        out.push(points[j]);
        i = j;
    }
    out
}

/// Length of a polyline (m).
pub fn path_length_m(points: &[Vec3]) -> f32 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}
