//! The reference path: the expert's dense route reduced to a few waypoints, as R2R's paths are
//! a handful of navigation-graph nodes (VLN-CE val_unseen: 5.9 points on average).

use glam::Vec3;

/// How far (m) the route may stray from the reduced polyline (Douglas-Peucker tolerance).
const TOLERANCE_M: f32 = 0.35;
/// Longest segment (m) of the reduced path; longer ones are split evenly, as R2R's graph nodes
/// are roughly two metres apart.
const MAX_SEGMENT_M: f32 = 2.6;

/// The dense route `points` (start first, goal last) reduced to waypoints: Douglas-Peucker,
/// then long segments split evenly. The first and last points are kept exactly.
///
/// ```
/// use glam::Vec3;
/// let route: Vec<Vec3> = (0..=20).map(|i| Vec3::new(i as f32 * 0.25, 0.0, 0.0)).collect();
/// let waypoints = sasra_episodes::reference_points(&route);
/// assert_eq!(waypoints.first(), route.first());
/// assert_eq!(waypoints.last(), route.last());
/// assert_eq!(waypoints.len(), 3); // 5 m straight: one split
/// ```
pub fn reference_points(points: &[Vec3]) -> Vec<Vec3> {
    if points.len() < 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    douglas_peucker(points, 0, points.len() - 1, &mut keep);
    let corners: Vec<Vec3> = points
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect();
    split_long(&corners)
}

fn douglas_peucker(points: &[Vec3], a: usize, b: usize, keep: &mut [bool]) {
    if b <= a + 1 {
        return;
    }
    let (worst, d) = (a + 1..b)
        .map(|i| (i, distance_to_segment(points[i], points[a], points[b])))
        .fold((a, -1.0), |best, x| if x.1 > best.1 { x } else { best });
    if d > TOLERANCE_M {
        keep[worst] = true;
        douglas_peucker(points, a, worst, keep);
        douglas_peucker(points, worst, b, keep);
    }
}

fn distance_to_segment(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

fn split_long(corners: &[Vec3]) -> Vec<Vec3> {
    let mut out = vec![corners[0]];
    for w in corners.windows(2) {
        let parts = (w[0].distance(w[1]) / MAX_SEGMENT_M).ceil().max(1.0) as usize;
        for k in 1..parts {
            out.push(w[0].lerp(w[1], k as f32 / parts as f32));
        }
        out.push(w[1]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_keeps_its_corner() {
        let mut route: Vec<Vec3> = (0..=8)
            .map(|i| Vec3::new(i as f32 * 0.25, 0.0, 0.0))
            .collect();
        route.extend((1..=8).map(|i| Vec3::new(2.0, 0.0, i as f32 * 0.25)));
        let w = reference_points(&route);
        assert_eq!(
            w,
            [route[0], Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 2.0)]
        );
    }

    #[test]
    fn short_routes_are_kept() {
        let one = [Vec3::ONE];
        assert_eq!(reference_points(&one), one);
        let two = [Vec3::ZERO, Vec3::X];
        assert_eq!(reference_points(&two), two);
    }
}
