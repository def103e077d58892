//! Pearson's and Spearman's correlations, undefined (`None`) where they have no value rather
//! than NaN.

/// Fewer pairs than this have no correlation worth a number (two points are always on a line).
const MIN_PAIRS: usize = 3;

/// Pearson's correlation of `x` and `y`; `None` when there are fewer than 3 pairs or either
/// side does not vary.
///
/// ```
/// use sasra_stats::pearson;
/// // dx = [-2, -1, 0, 1, 2], dy = [-1, -2, 1, 0, 2]: 8 / sqrt(10 * 10).
/// let r = pearson(&[1.0, 2.0, 3.0, 4.0, 5.0], &[2.0, 1.0, 4.0, 3.0, 5.0]).unwrap();
/// assert!((r - 0.8).abs() < 1e-12);
/// assert_eq!(pearson(&[1.0, 2.0, 3.0], &[7.0, 7.0, 7.0]), None);
/// ```
///
/// # Panics
/// When `x` and `y` differ in length.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    assert_eq!(x.len(), y.len(), "a correlation needs pairs");
    if x.len() < MIN_PAIRS || constant(x) || constant(y) {
        return None;
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then(|| r.clamp(-1.0, 1.0))
}

/// Spearman's rank correlation: Pearson's of the ranks, ties given their average rank (as
/// `scipy.stats.spearmanr` does); `None` where [`pearson`] is.
///
/// ```
/// use sasra_stats::spearman;
/// // ranks [1, 2.5, 2.5, 4] and [1, 3, 2, 4]: 4.5 / sqrt(4.5 * 5) = 3 / sqrt(10).
/// let rho = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 4.0]).unwrap();
/// assert!((rho - 3.0 / 10f64.sqrt()).abs() < 1e-12);
/// ```
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    pearson(&ranks(x), &ranks(y))
}

/// The 1-based ranks of `v`, ties sharing their average rank.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
    let mut out = vec![0.0; v.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && v[order[end]] == v[order[start]] {
            end += 1;
        }
        // Positions start..end hold one value: ranks start+1 ..= end, averaged.
        let rank = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            out[i] = rank;
        }
        start = end;
    }
    out
}

fn constant(v: &[f64]) -> bool {
    v.iter().all(|x| *x == v[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_share_their_average_rank() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
        assert_eq!(ranks(&[5.0, 5.0, 5.0]), vec![2.0, 2.0, 2.0]);
        assert!(ranks(&[]).is_empty());
    }

    #[test]
    fn a_line_is_one_and_a_constant_or_too_few_pairs_is_undefined() {
        let x: Vec<f64> = (0..20).map(f64::from).collect();
        let up: Vec<f64> = x.iter().map(|v| 4.0 * v + 1.0).collect();
        let down: Vec<f64> = x.iter().map(|v| -v * v).collect();
        assert!((pearson(&x, &up).unwrap() - 1.0).abs() < 1e-12);
        assert!((spearman(&x, &down).unwrap() + 1.0).abs() < 1e-12);
        assert!(pearson(&x, &down).unwrap() > -1.0);
        assert_eq!(pearson(&x, &[0.1; 20]), None);
        assert_eq!(spearman(&[0.1; 20], &x), None);
        assert_eq!(pearson(&[1.0, 2.0], &[2.0, 1.0]), None);
        assert_eq!(spearman(&[], &[]), None);
    }
}
