//! A port of fastdtw 0.3.4's compiled module, `fastdtw/_fastdtw.pyx`, which `import fastdtw`
//! prefers whenever the C++ extension built at install time.
//!
//! It differs from the pure-Python module in three ways that change results on some inputs:
//! ties go to the diagonal (`up` only when strictly smaller than both, then `left` when
//! strictly smaller than the diagonal); the window is built from per-row bounds of the coarse
//! path rather than from a set of cells; and a diagonal step into a row's first column past the
//! row above's last column is not allowed.

use crate::dtw::{euclidean_distance, reduce_by_half, DtwResult, Point};
use crate::validate::check_series;
use crate::MetricsError;

/// The compiled fastdtw 0.3.4's distance (`fastdtw._fastdtw.fastdtw(x, y, radius, dist)[0]`).
///
/// ```
/// let x = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
/// assert_eq!(sasra_metrics::fastdtw_compiled(&x, &x, 1).unwrap(), 0.0);
/// ```
pub fn fastdtw_compiled(x: &[Point], y: &[Point], radius: usize) -> Result<f64, MetricsError> {
    fastdtw_compiled_with_path(x, y, radius).map(|r| r.distance)
}

/// The compiled fastdtw 0.3.4 with its path. Fails where the window misses the last cell.
pub fn fastdtw_compiled_with_path(
    x: &[Point],
    y: &[Point],
    radius: usize,
) -> Result<DtwResult, MetricsError> {
    check_series(x, "x")?;
    check_series(y, "y")?;
    rec(x, y, radius)
}

fn rec(x: &[Point], y: &[Point], radius: usize) -> Result<DtwResult, MetricsError> {
    let min_time_size = radius.saturating_add(2);
    let bounds = if x.len() < min_time_size || y.len() < min_time_size {
        vec![(0, y.len() - 1); x.len()]
    } else {
        let coarse = rec(&reduce_by_half(x), &reduce_by_half(y), radius)?;
        expand_bounds(&coarse.path, x.len(), y.len(), radius)
    };
    windowed(x, y, &bounds).ok_or(MetricsError::Unreachable {
        radius,
        len_x: x.len(),
        len_y: y.len(),
    })
}

/// `__expand_window`'s steps 1-3: inclusive `(low, high)` y bounds per fine row.
fn expand_bounds(
    path: &[(usize, usize)],
    len_x: usize,
    len_y: usize,
    radius: usize,
) -> Vec<(usize, usize)> {
    let coarse = grow(&path_bounds(path), path.last().map_or(0, |p| p.1), radius);
    let rows = len_x.min(2 * coarse.len());
    (0..rows)
        .map(|x| {
            let (low, high) = coarse[x / 2];
            (2 * low, (len_y - 1).min(2 * high + 1))
        })
        .collect()
}

/// Step 1: the first and last y of the path in each x.
fn path_bounds(path: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut bounds: Vec<(usize, usize)> = Vec::new();
    for &(x, y) in path {
        match bounds.get_mut(x) {
            Some(b) => b.1 = y,
            None => bounds.push((y, y)),
        }
    }
    bounds
}

/// Step 2: widen by `radius` rows and columns; `radius` more rows copy the last.
fn grow(bounds: &[(usize, usize)], max_y: usize, radius: usize) -> Vec<(usize, usize)> {
    let max_x = bounds.len() - 1;
    let mut grown: Vec<(usize, usize)> = (0..=max_x)
        .map(|x| {
            let low = bounds[x.saturating_sub(radius)].0.saturating_sub(radius);
            let high = (max_y + radius).min(bounds[max_x.min(x + radius)].1 + radius);
            (low, high)
        })
        .collect();
    let last = grown[max_x];
    grown.extend(std::iter::repeat_n(last, radius));
    grown
}

/// `__dtw` over the bounded window, with the compiled module's neighbour rules and order.
fn windowed(x: &[Point], y: &[Point], bounds: &[(usize, usize)]) -> Option<DtwResult> {
    let mut cost: Vec<Vec<(f64, Prev)>> = Vec::with_capacity(bounds.len());
    for (i, &(low, high)) in bounds.iter().enumerate() {
        let mut row: Vec<(f64, Prev)> = Vec::with_capacity(high + 1 - low);
        for (j, y_j) in y.iter().enumerate().take(high + 1).skip(low) {
            let dt = euclidean_distance(&x[i], y_j);
            let above = i.checked_sub(1).map(|k| (&cost[k], bounds[k]));
            row.push(choose(i, j, low, &row, above, dt));
        }
        cost.push(row);
    }
    backtrack(&cost, bounds, x.len(), y.len())
}

/// Where a cell's cost came from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Prev {
    Origin,
    Cell(usize, usize),
    /// All neighbours were missing: the compiled module would read out of bounds.
    Missing,
}

type Above<'a> = Option<(&'a Vec<(f64, Prev)>, (usize, usize))>;

/// `if d_up < d_left and d_up < d_corner: up; elif d_left < d_corner: left; else: corner`.
fn choose(
    i: usize,
    j: usize,
    low: usize,
    row: &[(f64, Prev)],
    above: Above,
    dt: f64,
) -> (f64, Prev) {
    if (i, j) == (0, 0) {
        return (dt, Prev::Origin);
    }
    let inf = (f64::INFINITY, Prev::Missing);
    let left = if j > low {
        (row[j - 1 - low].0, Prev::Cell(i, j - 1))
    } else {
        inf
    };
    let (up, corner) = match above {
        // Rows' lower bounds never decrease, so `j >= p_low` here; a miss reads as missing.
        Some((prev, (p_low, p_high))) if j <= p_high && j >= p_low => {
            let up = (prev[j - p_low].0, Prev::Cell(i - 1, j));
            let corner = if j > p_low {
                (prev[j - 1 - p_low].0, Prev::Cell(i - 1, j - 1))
            } else {
                inf
            };
            (up, corner)
        }
        _ => (inf, inf),
    };
    let best = if up.0 < left.0 && up.0 < corner.0 {
        up
    } else if left.0 < corner.0 {
        left
    } else {
        corner
    };
    (best.0 + dt, best.1)
}

/// Follows `prev` from the window's last cell, which must be `(len_x - 1, len_y - 1)`.
fn backtrack(
    cost: &[Vec<(f64, Prev)>],
    bounds: &[(usize, usize)],
    len_x: usize,
    len_y: usize,
) -> Option<DtwResult> {
    let (&(low, high), last) = (bounds.last()?, cost.last()?);
    if bounds.len() != len_x || high != len_y - 1 {
        return None;
    }
    let distance = last.last()?.0;
    let mut path = vec![(len_x - 1, high)];
    let mut prev = last[high - low].1;
    while let Prev::Cell(i, j) = prev {
        path.push((i, j));
        prev = cost.get(i)?.get(j.checked_sub(bounds[i].0)?)?.1;
    }
    if prev != Prev::Origin {
        return None;
    }
    path.reverse();
    Some(DtwResult { distance, path })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fastdtw_with_path;

    #[test]
    fn ties_go_to_the_diagonal() {
        // fastdtw._fastdtw.dtw on three and two equal points: [(0, 0), (1, 0), (2, 1)];
        // fastdtw(6 x 5 equal points, radius=1): the diagonal after one step down.
        let zeros = |n| vec![[0.0; 3]; n];
        let got = rec(&zeros(3), &zeros(2), 1).unwrap();
        assert_eq!(got.path, vec![(0, 0), (1, 0), (2, 1)]);
        let got = fastdtw_compiled_with_path(&zeros(6), &zeros(5), 1).unwrap();
        assert_eq!(
            got.path,
            vec![(0, 0), (1, 0), (2, 1), (3, 2), (4, 3), (5, 4)]
        );
        // The pure-Python module walks the edges instead.
        let python = fastdtw_with_path(&zeros(6), &zeros(5), 1).unwrap();
        assert_eq!(python.path[..5], [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4)]);
    }

    #[test]
    fn bounds_widen_the_coarse_path_by_the_radius() {
        // Coarse diagonal of a 2x2 grid at radius 1 covers every column of a 4x4 grid.
        assert_eq!(expand_bounds(&[(0, 0), (1, 1)], 4, 4, 1), vec![(0, 3); 4]);
        assert_eq!(
            expand_bounds(&[(0, 0), (1, 1)], 4, 4, 0),
            vec![(0, 1), (0, 1), (2, 3), (2, 3)]
        );
    }
}
