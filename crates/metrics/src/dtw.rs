//! Dynamic time warping: exact, and a faithful port of fastdtw 0.3.4's pure-Python
//! `fastdtw/fastdtw.py` (the package VLN-CE pins in its `requirements.txt`).
//!
//! Both use the Euclidean point distance of VLN-CE's `euclidean_distance` and keep fastdtw's
//! tie-breaking: a cell takes the first of `(i-1, j)`, `(i, j-1)`, `(i-1, j-1)` whose cost plus
//! the cell's distance is smallest (Python's `min` returns the first minimum).

use std::collections::HashSet;
use std::ops::Range;

use crate::validate::check_series;
use crate::MetricsError;

/// A point in Habitat's frame, metres.
pub type Point = [f64; 3];

/// A DTW distance and the warping path that realises it.
#[derive(Debug, Clone, PartialEq)]
pub struct DtwResult {
    /// The sum of point distances along `path`.
    pub distance: f64,
    /// `(index in x, index in y)` from `(0, 0)` to `(len_x - 1, len_y - 1)`.
    pub path: Vec<(usize, usize)>,
}

/// Euclidean distance, rounded as numpy's `np.linalg.norm(b - a, ord=2)` is on an FMA machine
/// (OpenBLAS `ddot` accumulates with fused multiply-adds), so that sums match bit for bit.
///
/// ```
/// assert_eq!(sasra_metrics::euclidean_distance(&[0.0, 0.0, 0.0], &[3.0, 0.0, 4.0]), 5.0);
/// ```
pub fn euclidean_distance(a: &Point, b: &Point) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    d[2].mul_add(d[2], d[1].mul_add(d[1], d[0] * d[0])).sqrt()
}

/// Exact DTW distance between two non-empty series (fastdtw's `dtw(x, y, dist)`).
///
/// ```
/// let x = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
/// assert_eq!(sasra_metrics::dtw(&x, &x).unwrap(), 0.0);
/// ```
pub fn dtw(x: &[Point], y: &[Point]) -> Result<f64, MetricsError> {
    dtw_with_path(x, y).map(|r| r.distance)
}

/// Exact DTW with its warping path.
pub fn dtw_with_path(x: &[Point], y: &[Point]) -> Result<DtwResult, MetricsError> {
    check_series(x, "x")?;
    check_series(y, "y")?;
    windowed_dtw(x, y, &full_window(x.len(), y.len())).ok_or(unreachable(0, x, y))
}

/// fastdtw 0.3.4's approximate DTW distance (`fastdtw(x, y, radius, dist)[0]`).
///
/// ```
/// let x = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
/// assert_eq!(sasra_metrics::fastdtw(&x, &x, 1).unwrap(), 0.0);
/// ```
pub fn fastdtw(x: &[Point], y: &[Point], radius: usize) -> Result<f64, MetricsError> {
    fastdtw_with_path(x, y, radius).map(|r| r.distance)
}

/// fastdtw 0.3.4 with its warping path. Radius 0 fails where fastdtw itself raises.
pub fn fastdtw_with_path(
    x: &[Point],
    y: &[Point],
    radius: usize,
) -> Result<DtwResult, MetricsError> {
    check_series(x, "x")?;
    check_series(y, "y")?;
    fastdtw_rec(x, y, radius)
}

/// `__fastdtw`: exact below `radius + 2` points, else coarsen, recurse and refine in a window.
fn fastdtw_rec(x: &[Point], y: &[Point], radius: usize) -> Result<DtwResult, MetricsError> {
    let min_time_size = radius.saturating_add(2);
    if x.len() < min_time_size || y.len() < min_time_size {
        return windowed_dtw(x, y, &full_window(x.len(), y.len())).ok_or(unreachable(radius, x, y));
    }
    let coarse = fastdtw_rec(&reduce_by_half(x), &reduce_by_half(y), radius)?;
    expand_window(&coarse.path, x.len(), y.len(), radius)
        .and_then(|window| windowed_dtw(x, y, &window))
        .ok_or(unreachable(radius, x, y))
}

fn unreachable(radius: usize, x: &[Point], y: &[Point]) -> MetricsError {
    MetricsError::Unreachable {
        radius,
        len_x: x.len(),
        len_y: y.len(),
    }
}

/// `__reduce_by_half`: means of adjacent pairs; an odd last point is dropped.
pub(crate) fn reduce_by_half(x: &[Point]) -> Vec<Point> {
    x.chunks_exact(2)
        .map(|p| std::array::from_fn(|k| (p[0][k] + p[1][k]) / 2.0))
        .collect()
}

/// Per row of `x`, the range of `y` indices inside the window.
type Window = Vec<Range<usize>>;

fn full_window(len_x: usize, len_y: usize) -> Window {
    vec![0..len_y; len_x]
}

/// `__expand_window`: grow each coarse path cell to its `(2r+1)^2` neighbourhood, map each
/// cell to its 2x2 block at the finer level, then keep, per row, the first run of window cells
/// at or after the previous row's start. `None` where a row is left empty: fastdtw raises there.
fn expand_window(
    path: &[(usize, usize)],
    len_x: usize,
    len_y: usize,
    radius: usize,
) -> Option<Window> {
    let fine = fine_cells(&neighbourhood(path, radius));
    let mut window = Vec::with_capacity(len_x);
    let mut start_j = 0;
    for i in 0..len_x {
        let row = first_run(&fine, i, start_j..len_y)?;
        start_j = row.start;
        window.push(row);
    }
    Some(window)
}

fn neighbourhood(path: &[(usize, usize)], radius: usize) -> HashSet<(i64, i64)> {
    let r = i64::try_from(radius).unwrap_or(i64::MAX);
    let mut cells = HashSet::new();
    for &(i, j) in path {
        let (i, j) = (i as i64, j as i64);
        for a in -r..=r {
            for b in -r..=r {
                cells.insert((i + a, j + b));
            }
        }
    }
    cells
}

fn fine_cells(coarse: &HashSet<(i64, i64)>) -> HashSet<(i64, i64)> {
    let mut cells = HashSet::with_capacity(coarse.len() * 4);
    for &(i, j) in coarse {
        for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            cells.insert((i * 2 + a, j * 2 + b));
        }
    }
    cells
}

/// The first run of consecutive window cells of row `i` within `js`.
fn first_run(cells: &HashSet<(i64, i64)>, i: usize, js: Range<usize>) -> Option<Range<usize>> {
    let inside = |j: usize| cells.contains(&(i as i64, j as i64));
    let start = js.clone().find(|&j| inside(j))?;
    let end = (start..js.end).find(|&j| !inside(j)).unwrap_or(js.end);
    Some(start..end)
}

/// Which neighbour a cell's cost came from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    Up,
    Left,
    Diag,
}

/// `__dtw` restricted to `window`: the DP in fastdtw's 1-based layout, `D[0, 0] = 0`.
fn windowed_dtw(x: &[Point], y: &[Point], window: &Window) -> Option<DtwResult> {
    let mut table = Table {
        window,
        rows: Vec::with_capacity(x.len()),
    };
    for (i, js) in window.iter().enumerate() {
        let mut row = Vec::with_capacity(js.len());
        for j in js.clone() {
            let dt = euclidean_distance(&x[i], &y[j]);
            row.push(table.best(i + 1, j + 1, dt, &row));
        }
        table.rows.push(row);
    }
    table.backtrack(x.len(), y.len())
}

/// The DP table: `rows[i]` holds the cells of `window[i]`, 0-based.
struct Table<'a> {
    window: &'a Window,
    rows: Vec<Vec<(f64, Step)>>,
}

impl Table<'_> {
    /// `D[i, j]` (1-based), infinite outside the window; `row` is row `i` built so far.
    fn cost(&self, i: usize, j: usize, row: &[(f64, Step)]) -> f64 {
        match (i, j) {
            (0, 0) => 0.0,
            (0, _) | (_, 0) => f64::INFINITY,
            _ if i - 1 == self.rows.len() => self
                .cell_in(i - 1, j - 1, row)
                .map_or(f64::INFINITY, |c| c.0),
            _ => self.cell(i - 1, j - 1).map_or(f64::INFINITY, |c| c.0),
        }
    }

    fn cell(&self, i: usize, j: usize) -> Option<(f64, Step)> {
        self.cell_in(i, j, self.rows.get(i)?)
    }

    fn cell_in(&self, i: usize, j: usize, row: &[(f64, Step)]) -> Option<(f64, Step)> {
        let js = self.window.get(i)?;
        js.contains(&j)
            .then(|| row.get(j - js.start).copied())
            .flatten()
    }

    /// Python's `min(up, left, diag, key=cost)`: the first minimum wins.
    fn best(&self, i: usize, j: usize, dt: f64, row: &[(f64, Step)]) -> (f64, Step) {
        let mut best = (self.cost(i - 1, j, row) + dt, Step::Up);
        for (cost, step) in [
            (self.cost(i, j - 1, row), Step::Left),
            (self.cost(i - 1, j - 1, row), Step::Diag),
        ] {
            if cost + dt < best.0 {
                best = (cost + dt, step);
            }
        }
        best
    }

    /// Walks back from `D[len_x, len_y]`; `None` where fastdtw would index a missing cell.
    fn backtrack(&self, len_x: usize, len_y: usize) -> Option<DtwResult> {
        let distance = self.cell(len_x.checked_sub(1)?, len_y.checked_sub(1)?)?.0;
        let mut path = Vec::with_capacity(len_x + len_y);
        let (mut i, mut j) = (len_x, len_y);
        while (i, j) != (0, 0) {
            let step = self.cell(i.checked_sub(1)?, j.checked_sub(1)?)?.1;
            path.push((i - 1, j - 1));
            (i, j) = match step {
                Step::Up => (i - 1, j),
                Step::Left => (i, j - 1),
                Step::Diag => (i - 1, j - 1),
            };
        }
        path.reverse();
        Some(DtwResult { distance, path })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(values: &[f64]) -> Vec<Point> {
        values.iter().map(|&v| [v, 0.0, 0.0]).collect()
    }

    #[test]
    fn fastdtw_docstring_example() {
        // fastdtw's own docstring: fastdtw([1, 2, 3, 4, 5], [2, 3, 4]) ==
        // (2.0, [(0, 0), (1, 0), (2, 1), (3, 2), (4, 2)]), and dtw gives the same.
        let (x, y) = (line(&[1.0, 2.0, 3.0, 4.0, 5.0]), line(&[2.0, 3.0, 4.0]));
        let want = vec![(0, 0), (1, 0), (2, 1), (3, 2), (4, 2)];
        for got in [
            fastdtw_with_path(&x, &y, 1).unwrap(),
            dtw_with_path(&x, &y).unwrap(),
        ] {
            assert_eq!(
                got,
                DtwResult {
                    distance: 2.0,
                    path: want.clone()
                }
            );
        }
    }

    #[test]
    fn ties_go_to_up_then_left_then_diagonal() {
        // All distances are 0, so every cell ties and takes (i - 1, j), then (i, j - 1): read
        // back from (2, 1), the path climbs to row 0 before it turns left.
        let x = line(&[0.0, 0.0, 0.0]);
        let got = dtw_with_path(&x, &line(&[0.0, 0.0])).unwrap();
        assert_eq!(got.path, vec![(0, 0), (0, 1), (1, 1), (2, 1)]);
    }

    #[test]
    fn reduce_by_half_averages_pairs_and_drops_an_odd_tail() {
        let got = reduce_by_half(&line(&[1.0, 3.0, 5.0, 9.0, 100.0]));
        assert_eq!(got, line(&[2.0, 7.0]));
    }

    #[test]
    fn expand_window_grows_a_diagonal_by_the_radius() {
        // Coarse diagonal (0,0), (1,1) at radius 1 covers the whole 2x2 coarse grid and more,
        // so every fine row of a 4x4 grid is full.
        let window = expand_window(&[(0, 0), (1, 1)], 4, 4, 1).unwrap();
        assert_eq!(window, vec![0..4; 4]);
        // At radius 0 a diagonal keeps its 2x2 blocks only.
        let window = expand_window(&[(0, 0), (1, 1)], 4, 4, 0).unwrap();
        assert_eq!(window, vec![0..2, 0..2, 2..4, 2..4]);
    }

    #[test]
    fn radius_zero_on_odd_lengths_fails_as_fastdtw_does() {
        let x = line(&[0.0, 1.0, 2.0]);
        assert!(matches!(
            fastdtw(&x, &x, 0),
            Err(MetricsError::Unreachable { radius: 0, .. })
        ));
    }

    #[test]
    fn bad_series_are_errors() {
        let x = line(&[0.0, 1.0]);
        assert_eq!(dtw(&[], &x), Err(MetricsError::EmptySeries { series: "x" }));
        assert_eq!(
            fastdtw(&x, &[], 1),
            Err(MetricsError::EmptySeries { series: "y" })
        );
        let nan = line(&[0.0, f64::NAN]);
        assert!(matches!(
            fastdtw(&x, &nan, 1),
            Err(MetricsError::NonFinite { index: 1, .. })
        ));
    }
}
