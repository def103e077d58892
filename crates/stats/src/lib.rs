//! Bootstrap intervals over episodes and seeds, paired differences on the same episodes, their
//! p-values, Holm's correction, and statistics that may be undefined (correlations).
//!
//! A figure is the mean of a per-episode metric over every (seed, episode) evaluated; its 95%
//! interval is the percentile bootstrap over both: each resample draws the seeds with
//! replacement and the episodes with replacement (the same draw of episodes for every seed,
//! since every seed is evaluated on the same episodes), and takes the mean over the drawn
//! pairs. A paired difference resamples the per-(seed, episode) differences of two agents the
//! same way, so what the two share (an episode's difficulty) cancels; its two-sided p-value
//! comes from the same resamples ([`paired_test`]).

use sasra_scene::Rng;
use serde::Serialize;

mod correlation;

pub use correlation::{pearson, ranks, spearman};

/// Resamples per interval when the caller has no reason to choose.
pub const RESAMPLES: usize = 2000;

/// A mean with its 95% bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

/// What a paired difference says about a claim that one agent beats another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The 95% interval of the difference lies on the claimed side of zero.
    Supports,
    /// It lies on the other side.
    Contradicts,
    /// It holds zero.
    CannotTell,
}

impl Verdict {
    /// The verdict on "the difference is positive" given its interval.
    pub fn of(d: &Interval) -> Verdict {
        if d.lo > 0.0 {
            Verdict::Supports
        } else if d.hi < 0.0 {
            Verdict::Contradicts
        } else {
            Verdict::CannotTell
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Verdict::Supports => "supports",
            Verdict::Contradicts => "contradicts",
            Verdict::CannotTell => "cannot tell",
        }
    }
}

/// The mean of `values[seed][episode]` and its 95% interval from `resamples` bootstrap
/// resamples drawn from `rng_seed` (same inputs, same interval).
///
/// # Panics
/// When there is no seed, no episode, or the seeds hold different numbers of episodes: the
/// caller aligns them first.
pub fn bootstrap(values: &[Vec<f64>], resamples: usize, rng_seed: u64) -> Interval {
    let (mean, means) = resampled_means(values, resamples, rng_seed);
    percentile_interval(mean, &means)
}

/// The mean of `values[seed][episode]` and the sorted means of its bootstrap resamples.
fn resampled_means(values: &[Vec<f64>], resamples: usize, rng_seed: u64) -> (f64, Vec<f64>) {
    let seeds = values.len();
    assert!(seeds > 0, "bootstrap of no seeds");
    let episodes = values[0].len();
    assert!(episodes > 0, "bootstrap of no episodes");
    assert!(
        values.iter().all(|v| v.len() == episodes),
        "every seed must hold the same episodes"
    );
    let mean = values.iter().flatten().sum::<f64>() / (seeds * episodes) as f64;
    let mut draw = GridDraw::new(seeds, episodes, rng_seed);
    let mut means = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let (drawn_seeds, drawn_eps) = draw.next();
        let mut sum = 0.0;
        for &s in drawn_seeds {
            let row = &values[s];
            sum += drawn_eps.iter().map(|&e| row[e]).sum::<f64>();
        }
        means.push(sum / (seeds * episodes) as f64);
    }
    means.sort_by(f64::total_cmp);
    (mean, means)
}

/// Draws of seeds and episodes with replacement, as [`bootstrap`] resamples them.
struct GridDraw {
    rng: Rng,
    seeds: Vec<usize>,
    episodes: Vec<usize>,
}

impl GridDraw {
    fn new(seeds: usize, episodes: usize, rng_seed: u64) -> GridDraw {
        GridDraw {
            rng: Rng::derive(rng_seed, 0xb007_0000),
            seeds: vec![0; seeds],
            episodes: vec![0; episodes],
        }
    }

    /// The next resample: the drawn seeds, then the drawn episodes.
    fn next(&mut self) -> (&[usize], &[usize]) {
        let (n_seeds, n_eps) = (self.seeds.len(), self.episodes.len());
        for s in self.seeds.iter_mut() {
            *s = self.rng.range_usize(0, n_seeds);
        }
        for e in self.episodes.iter_mut() {
            *e = self.rng.range_usize(0, n_eps);
        }
        (&self.seeds, &self.episodes)
    }
}

fn percentile_interval(mean: f64, sorted: &[f64]) -> Interval {
    Interval {
        mean,
        lo: quantile(sorted, 0.025),
        hi: quantile(sorted, 0.975),
    }
}

/// A statistic of `n` items that is not a mean (an F1 score, an IoU) and its 95% percentile
/// bootstrap interval: `stat` gets the indices of a resample (all of `0..n` for the point
/// value), `resamples` times, drawn from `rng_seed`.
///
/// # Panics
/// When `n` is 0.
pub fn bootstrap_statistic(
    n: usize,
    resamples: usize,
    rng_seed: u64,
    stat: impl Fn(&[usize]) -> f64,
) -> Interval {
    assert!(n > 0, "bootstrap of no items");
    let all: Vec<usize> = (0..n).collect();
    let mean = stat(&all);
    let mut rng = Rng::derive(rng_seed, 0xb007_0001);
    let mut idx = vec![0usize; n];
    let mut values: Vec<f64> = (0..resamples)
        .map(|_| {
            for i in idx.iter_mut() {
                *i = rng.range_usize(0, n);
            }
            stat(&idx)
        })
        .collect();
    values.sort_by(f64::total_cmp);
    percentile_interval(mean, &values)
}

/// `a - b` per (seed, episode), bootstrapped as [`bootstrap`] does.
///
/// # Panics
/// When `a` and `b` are not the same seeds by the same episodes.
pub fn paired(a: &[Vec<f64>], b: &[Vec<f64>], resamples: usize, rng_seed: u64) -> Interval {
    paired_test(a, b, resamples, rng_seed).difference
}

/// A paired difference with its two-sided bootstrap p-value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PairedTest {
    pub difference: Interval,
    pub p_value: f64,
}

/// `a - b` per (seed, episode), bootstrapped as [`bootstrap`] does (the same interval as
/// [`paired`]), and the two-sided p-value of "the difference is zero" from the same resamples:
/// `min(1, 2 * min(1 + #{d* <= 0}, 1 + #{d* >= 0}) / (1 + resamples))`. The ones added keep a
/// p-value that no resample reached from reading 0 (Davison and Hinkley's Monte Carlo p-value),
/// so the smallest it can be is `2 / (1 + resamples)`.
///
/// # Panics
/// When `a` and `b` are not the same seeds by the same episodes.
pub fn paired_test(a: &[Vec<f64>], b: &[Vec<f64>], resamples: usize, rng_seed: u64) -> PairedTest {
    assert_eq!(a.len(), b.len(), "paired agents need the same seeds");
    let diff: Vec<Vec<f64>> = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.len(), y.len(), "paired agents need the same episodes");
            x.iter().zip(y).map(|(p, q)| p - q).collect()
        })
        .collect();
    let (mean, means) = resampled_means(&diff, resamples, rng_seed);
    PairedTest {
        difference: percentile_interval(mean, &means),
        p_value: two_sided_p(&means),
    }
}

/// The two-sided bootstrap p-value of zero from resampled differences (any order).
fn two_sided_p(resampled: &[f64]) -> f64 {
    let below = resampled.iter().filter(|d| **d <= 0.0).count();
    let above = resampled.iter().filter(|d| **d >= 0.0).count();
    let tail = (below.min(above) + 1) as f64 / (resampled.len() + 1) as f64;
    (2.0 * tail).min(1.0)
}

/// The family-wise error rate at which [`holm`]'s adjusted p-values are read.
pub const FAMILY_ALPHA: f64 = 0.05;

/// Holm-Bonferroni adjusted p-values, in the order of `p`: with the p-values sorted,
/// `p_(1) <= ... <= p_(m)`, the i-th adjusted one is `min(1, max_{j <= i} (m - j + 1) p_(j))`.
/// A hypothesis survives the correction at family-wise `alpha` when its adjusted p-value is
/// at most `alpha` (Holm 1979, step-down).
///
/// ```
/// // m = 3: 0.01 * 3 = 0.03, 0.02 * 2 = 0.04, 0.04 * 1 = 0.04; all survive at 0.05, where
/// // Bonferroni (0.03, 0.06, 0.12) would keep only the first.
/// let adjusted = sasra_stats::holm(&[0.04, 0.01, 0.02]);
/// assert_eq!(adjusted, vec![0.04, 0.03, 0.04]);
/// ```
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max((m - rank) as f64 * p[i]).min(1.0);
        adjusted[i] = running;
    }
    adjusted
}

/// A statistic that is not always defined (a correlation of values that do not vary), with
/// its 95% bootstrap interval, or why it has none: JSON holds no NaN, so an undefined
/// statistic is a reason, never a number.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Estimate {
    Defined {
        mean: f64,
        lo: f64,
        hi: f64,
        /// Resamples on which the statistic was undefined, left out of the interval.
        resamples_undefined: usize,
    },
    Undefined {
        undefined: String,
    },
}

impl Estimate {
    /// An interval every resample defined.
    pub fn of(i: Interval) -> Estimate {
        Estimate::Defined {
            mean: i.mean,
            lo: i.lo,
            hi: i.hi,
            resamples_undefined: 0,
        }
    }

    pub fn undefined(why: impl Into<String>) -> Estimate {
        Estimate::Undefined {
            undefined: why.into(),
        }
    }

    /// Its point value, where it has one.
    pub fn mean(&self) -> Option<f64> {
        match self {
            Estimate::Defined { mean, .. } => Some(*mean),
            Estimate::Undefined { .. } => None,
        }
    }
}

/// A statistic of the cells of a seeds-by-episodes grid that may be undefined, bootstrapped as
/// [`bootstrap`] resamples: `stat` gets the drawn seeds and the drawn episodes (all of each, in
/// order, for the point value). Resamples on which it is undefined are left out of the
/// interval and counted; when the point value is undefined, or more than half the resamples
/// are, the result is [`Estimate::Undefined`] with `why` (the caller knows what went missing).
///
/// # Panics
/// When `seeds` or `episodes` is 0.
pub fn bootstrap_grid(
    seeds: usize,
    episodes: usize,
    resamples: usize,
    rng_seed: u64,
    why: &str,
    stat: impl Fn(&[usize], &[usize]) -> Option<f64>,
) -> Estimate {
    assert!(seeds > 0 && episodes > 0, "bootstrap of an empty grid");
    let (all_seeds, all_eps): (Vec<usize>, Vec<usize>) =
        ((0..seeds).collect(), (0..episodes).collect());
    let Some(mean) = stat(&all_seeds, &all_eps) else {
        return Estimate::undefined(why);
    };
    let mut draw = GridDraw::new(seeds, episodes, rng_seed);
    let mut values: Vec<f64> = (0..resamples)
        .filter_map(|_| {
            let (s, e) = draw.next();
            stat(s, e)
        })
        .collect();
    let resamples_undefined = resamples - values.len();
    if values.is_empty() || 2 * resamples_undefined > resamples {
        return Estimate::undefined(format!(
            "{why} on {resamples_undefined} of {resamples} resamples"
        ));
    }
    values.sort_by(f64::total_cmp);
    let i = percentile_interval(mean, &values);
    Estimate::Defined {
        mean,
        lo: i.lo,
        hi: i.hi,
        resamples_undefined,
    }
}

/// The `q` quantile of sorted values, interpolated linearly between order statistics (numpy's
/// default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    match sorted.get(i + 1) {
        Some(next) => sorted[i] + frac * (next - sorted[i]),
        None => sorted[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_as_numpy_does() {
        // numpy.quantile([1, 2, 3, 4], [0.025, 0.5, 0.975]) = [1.075, 2.5, 3.925]
        let v = [1.0, 2.0, 3.0, 4.0];
        assert!((quantile(&v, 0.025) - 1.075).abs() < 1e-12);
        assert!((quantile(&v, 0.5) - 2.5).abs() < 1e-12);
        assert!((quantile(&v, 0.975) - 3.925).abs() < 1e-12);
    }

    #[test]
    fn a_constant_has_no_spread_and_the_same_seed_gives_the_same_interval() {
        let c = bootstrap(&[vec![0.25; 40], vec![0.25; 40]], 500, 1);
        assert_eq!((c.mean, c.lo, c.hi), (0.25, 0.25, 0.25));
        let v: Vec<f64> = (0..50).map(|i| f64::from(i % 7)).collect();
        assert_eq!(
            bootstrap(std::slice::from_ref(&v), 300, 9),
            bootstrap(std::slice::from_ref(&v), 300, 9)
        );
        assert_ne!(
            bootstrap(std::slice::from_ref(&v), 300, 9),
            bootstrap(&[v], 300, 10)
        );
    }

    #[test]
    fn a_success_rate_interval_is_as_wide_as_the_normal_approximation_says() {
        // 400 episodes, 80 successes: the standard error is sqrt(0.2 * 0.8 / 400) = 0.02, so
        // a 95% interval is about 0.2 -+ 0.039.
        let v: Vec<f64> = (0..400)
            .map(|i| if i % 5 == 0 { 1.0 } else { 0.0 })
            .collect();
        let ci = bootstrap(&[v], RESAMPLES, 3);
        assert!((ci.mean - 0.2).abs() < 1e-12);
        let half = (ci.hi - ci.lo) / 2.0;
        assert!((half - 0.0392).abs() < 0.006, "half-width {half}");
        assert!(ci.lo < 0.2 && ci.hi > 0.2);
    }

    #[test]
    fn a_statistic_of_resampled_items_matches_the_mean_bootstrap_for_a_mean() {
        let v: Vec<f64> = (0..300)
            .map(|i| if i % 4 == 0 { 1.0 } else { 0.0 })
            .collect();
        let by_mean = bootstrap(std::slice::from_ref(&v), 1000, 4);
        let by_stat = bootstrap_statistic(v.len(), 1000, 4, |idx| {
            idx.iter().map(|&i| v[i]).sum::<f64>() / idx.len() as f64
        });
        assert!((by_stat.mean - 0.25).abs() < 1e-12);
        assert!((by_stat.lo - by_mean.lo).abs() < 0.02 && (by_stat.hi - by_mean.hi).abs() < 0.02);
        assert!(by_stat.lo < 0.25 && by_stat.hi > 0.25);
    }

    #[test]
    fn seeds_that_disagree_widen_the_interval() {
        // The same episodes, but one seed solves every one and the other none: resampling
        // seeds must show that the mean is not known to within a few hundredths.
        let ci = bootstrap(&[vec![1.0; 100], vec![0.0; 100]], RESAMPLES, 5);
        assert!((ci.mean - 0.5).abs() < 1e-12);
        assert!(ci.lo <= 0.0 + 1e-12 && ci.hi >= 1.0 - 1e-12, "{ci:?}");
    }

    #[test]
    fn pairing_cancels_what_the_agents_share() {
        // Episode difficulty varies a lot, but b is always a 0.1 below a: unpaired intervals
        // overlap, the paired difference is exactly 0.1.
        let a: Vec<f64> = (0..60).map(|i| f64::from(i % 10) / 10.0).collect();
        let b: Vec<f64> = a.iter().map(|x| x - 0.1).collect();
        let d = paired(std::slice::from_ref(&a), std::slice::from_ref(&b), 500, 2);
        assert!((d.mean - 0.1).abs() < 1e-12 && (d.lo - 0.1).abs() < 1e-12);
        assert!((d.hi - 0.1).abs() < 1e-12);
        assert_eq!(Verdict::of(&d), Verdict::Supports);
        let (ia, ib) = (bootstrap(&[a], 500, 2), bootstrap(&[b], 500, 2));
        assert!(ia.lo < ib.hi, "unpaired intervals should overlap here");
        let flip = paired(&[ib_vec()], &[vec![0.5; 4]], 200, 1);
        assert_eq!(Verdict::of(&flip), Verdict::Contradicts);
        let zero = paired(&[vec![1.0, 0.0]], &[vec![0.0, 1.0]], 200, 1);
        assert_eq!(Verdict::of(&zero), Verdict::CannotTell);
    }

    #[test]
    fn a_paired_p_value_matches_the_normal_approximation() {
        // 400 differences of 0.1085 -+ 1 (standard deviation 1): the mean's standard error is
        // 1 / sqrt(400) = 0.05, z = 2.17, and the two-sided normal p-value is
        // 2 * (1 - Phi(2.17)) = 0.0300.
        let d: Vec<f64> = (0..400)
            .map(|i| 0.1085 + if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let t = paired_test(&[d], &[vec![0.0; 400]], RESAMPLES, 6);
        assert!((t.p_value - 0.030).abs() < 0.012, "p = {}", t.p_value);
        assert_eq!(Verdict::of(&t.difference), Verdict::Supports);
        // No resample on the far side: the smallest p-value there is, never 0.
        let sure = paired_test(&[vec![0.2; 30]], &[vec![0.1; 30]], 999, 1);
        assert_eq!(sure.p_value, 2.0 / 1000.0);
        let none = paired_test(&[vec![0.5; 30]], &[vec![0.5; 30]], 999, 1);
        assert_eq!(none.p_value, 1.0);
    }

    #[test]
    fn holm_adjusts_step_down_and_keeps_the_order() {
        let close = |a: Vec<f64>, b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
        };
        // m = 3: 0.02 * 3 = 0.06 already fails at 0.05, and nothing after it can pass.
        assert!(close(holm(&[0.02, 0.03, 0.04]), &[0.06, 0.06, 0.06]));
        // m = 4: 0.001 * 4 = 0.004 survives, 0.02 * 3 = 0.06 stops the rest.
        assert!(close(
            holm(&[0.03, 0.001, 0.04, 0.02]),
            &[0.06, 0.004, 0.06, 0.06]
        ));
        // Holm is not Bonferroni: 0.01 * 3, 0.02 * 2, 0.04 * 1 all survive.
        assert!(close(holm(&[0.04, 0.01, 0.02]), &[0.04, 0.03, 0.04]));
        // Monotone and clipped at 1.
        assert!(close(holm(&[0.6, 0.5]), &[1.0, 1.0]));
        assert!(holm(&[]).is_empty());
    }

    #[test]
    fn a_grid_statistic_resamples_as_the_mean_does_and_says_when_it_is_undefined() {
        let v = vec![
            (0..50).map(|i| f64::from(i % 3)).collect::<Vec<f64>>(),
            (0..50).map(|i| f64::from(i % 5)).collect(),
        ];
        let by_mean = bootstrap(&v, 500, 8);
        let by_grid = bootstrap_grid(2, 50, 500, 8, "never", |s, e| {
            let sum: f64 = s
                .iter()
                .map(|&s| e.iter().map(|&e| v[s][e]).sum::<f64>())
                .sum();
            Some(sum / (s.len() * e.len()) as f64)
        });
        assert_eq!(
            by_grid,
            Estimate::of(by_mean),
            "the same draws as bootstrap's"
        );
        let undefined = bootstrap_grid(2, 50, 500, 8, "no variation", |_, _| None);
        assert_eq!(undefined, Estimate::undefined("no variation"));
        assert_eq!(
            serde_json::to_string(&undefined).unwrap(),
            r#"{"undefined":"no variation"}"#
        );
        // Defined on the whole grid but on few resamples: undefined, and how often.
        let rare = bootstrap_grid(1, 10, 100, 8, "no variation", |_, e| {
            (e.iter().collect::<std::collections::BTreeSet<_>>().len() == 10).then_some(1.0)
        });
        match rare {
            Estimate::Undefined { undefined } => {
                assert!(undefined.starts_with("no variation on "), "{undefined}")
            }
            other => panic!("{other:?}"),
        }
    }

    fn ib_vec() -> Vec<f64> {
        vec![0.1, 0.2, 0.0, 0.1]
    }
}
