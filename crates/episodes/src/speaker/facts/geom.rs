//! Floor-plane geometry the facts are measured with.

use crate::speaker::turn::heading_change_deg;
use crate::PathSample;
use glam::Vec3;
use sasra_scene::{Aabb, Rect};

/// Where something is from the walker, facing along the route.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::speaker) enum Side {
    Left,
    Right,
    Ahead,
    Behind,
}

impl Side {
    /// The side of `target` seen from `p` facing `heading`; `None` when it is in between.
    pub(super) fn of(p: Vec3, heading: Vec3, target: Vec3) -> Option<Side> {
        let to = target - p;
        if to.x.hypot(to.z) < 1e-3 {
            return None;
        }
        let a = heading_change_deg(heading, to);
        match a.abs() {
            x if x < 25.0 => Some(Side::Ahead),
            x if x > 160.0 => Some(Side::Behind),
            x if (35.0..=145.0).contains(&x) => {
                Some(if a > 0.0 { Side::Left } else { Side::Right })
            }
            _ => None,
        }
    }

    pub(in crate::speaker) fn is_lateral(self) -> bool {
        matches!(self, Side::Left | Side::Right)
    }
}

/// The point of a box's footprint nearest `p`, on the floor.
pub(super) fn nearest_on(aabb: &Aabb, p: Vec3) -> Vec3 {
    Vec3::new(
        p.x.clamp(aabb.min.x, aabb.max.x),
        p.y,
        p.z.clamp(aabb.min.z, aabb.max.z),
    )
}

/// Distance on the floor from `p` to a box's footprint (0 inside it).
pub(super) fn floor_distance(aabb: &Aabb, p: Vec3) -> f32 {
    let q = nearest_on(aabb, p);
    (q.x - p.x).hypot(q.z - p.z)
}

/// Distance between two boxes' footprints on the floor.
pub(super) fn gap_2d(a: &Aabb, b: &Aabb) -> f32 {
    let dx = (a.min.x - b.max.x).max(b.min.x - a.max.x).max(0.0);
    let dz = (a.min.z - b.max.z).max(b.min.z - a.max.z).max(0.0);
    dx.hypot(dz)
}

/// The index of the route location nearest the box, if the route passes within `reach` of
/// its footprint.
pub(super) fn closest_pass(locations: &[Vec3], aabb: &Aabb, reach: f32) -> Option<usize> {
    locations
        .iter()
        .enumerate()
        .map(|(i, p)| (i, floor_distance(aabb, *p)))
        .filter(|(_, d)| *d < reach)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Whether the route comes nearest the box within `within` locations of location `i`: it is
/// passed there, not only seen from there.
pub(super) fn passed_at(locations: &[Vec3], aabb: &Aabb, i: usize, within: usize) -> bool {
    locations
        .iter()
        .enumerate()
        .min_by(|a, b| floor_distance(aabb, *a.1).total_cmp(&floor_distance(aabb, *b.1)))
        .is_some_and(|(n, _)| n.abs_diff(i) <= within)
}

pub(super) fn nearest_index(points: &[Vec3], p: Vec3) -> usize {
    points
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.distance(p).total_cmp(&b.1.distance(p)))
        .map_or(0, |(i, _)| i)
}

/// The direction of travel at route location `i`, smoothed over a few steps, if the route
/// moves there.
pub(super) fn travel_at(locs: &[Vec3], i: usize) -> Option<Vec3> {
    let (a, b) = (
        i.saturating_sub(2),
        (i + 2).min(locs.len().saturating_sub(1)),
    );
    let d = *locs.get(b)? - *locs.get(a)?;
    Vec3::new(d.x, 0.0, d.z).try_normalize()
}

/// The direction the agent faces at route location `i`: of travel, or at the start its
/// start heading.
pub(super) fn heading_at(path: &PathSample, i: usize) -> Vec3 {
    travel_at(&path.locations, i).unwrap_or_else(|| path.start.forward())
}

/// The side of `aabb` seen from route location `i`.
pub(super) fn side_at(path: &PathSample, i: usize, aabb: &Aabb) -> Option<Side> {
    let p = path.locations[i];
    Side::of(p, heading_at(path, i), nearest_on(aabb, p))
}

/// For a room at least twice as long as wide, whether `p` is within `reach` of one of its
/// short end walls.
pub(super) fn near_short_end(r: &Rect, p: Vec3, reach: f32) -> bool {
    if r.width() >= 2.0 * r.depth() {
        (p.x - r.x0).abs() < reach || (p.x - r.x1).abs() < reach
    } else if r.depth() >= 2.0 * r.width() {
        (p.z - r.z0).abs() < reach || (p.z - r.z1).abs() < reach
    } else {
        false
    }
}

/// Distances from a box's footprint to the room's four walls (x0, x1, z0, z1 sides).
pub(super) fn wall_gaps(r: &Rect, aabb: &Aabb) -> [f32; 4] {
    [
        aabb.min.x - r.x0,
        r.x1 - aabb.max.x,
        aabb.min.z - r.z0,
        r.z1 - aabb.max.z,
    ]
}
