//! Bootstrap intervals over episodes and seeds, and paired differences on the same episodes.
//!
//! A figure is the mean of a per-episode metric over every (seed, episode) evaluated; its 95%
//! interval is the percentile bootstrap over both: each resample draws the seeds with
//! replacement and the episodes with replacement (the same draw of episodes for every seed,
//! since every seed is evaluated on the same episodes), and takes the mean over the drawn
//! pairs. A paired difference resamples the per-(seed, episode) differences of two agents the
//! same way, so what the two share (an episode's difficulty) cancels.

use sasra_scene::Rng;
use serde::Serialize;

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
    let seeds = values.len();
    assert!(seeds > 0, "bootstrap of no seeds");
    let episodes = values[0].len();
    assert!(episodes > 0, "bootstrap of no episodes");
    assert!(
        values.iter().all(|v| v.len() == episodes),
        "every seed must hold the same episodes"
    );
    let mean = values.iter().flatten().sum::<f64>() / (seeds * episodes) as f64;
    let mut rng = Rng::derive(rng_seed, 0xb007_0000);
    let mut means = Vec::with_capacity(resamples);
    let mut drawn_seeds = vec![0usize; seeds];
    let mut drawn_eps = vec![0usize; episodes];
    for _ in 0..resamples {
        for s in drawn_seeds.iter_mut() {
            *s = rng.range_usize(0, seeds);
        }
        for e in drawn_eps.iter_mut() {
            *e = rng.range_usize(0, episodes);
        }
        let mut sum = 0.0;
        for &s in &drawn_seeds {
            let row = &values[s];
            sum += drawn_eps.iter().map(|&e| row[e]).sum::<f64>();
        }
        means.push(sum / (seeds * episodes) as f64);
    }
    means.sort_by(f64::total_cmp);
    Interval {
        mean,
        lo: quantile(&means, 0.025),
        hi: quantile(&means, 0.975),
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
    Interval {
        mean,
        lo: quantile(&values, 0.025),
        hi: quantile(&values, 0.975),
    }
}

/// `a - b` per (seed, episode), bootstrapped as [`bootstrap`] does.
///
/// # Panics
/// When `a` and `b` are not the same seeds by the same episodes.
pub fn paired(a: &[Vec<f64>], b: &[Vec<f64>], resamples: usize, rng_seed: u64) -> Interval {
    assert_eq!(a.len(), b.len(), "paired agents need the same seeds");
    let diff: Vec<Vec<f64>> = a
        .iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.len(), y.len(), "paired agents need the same episodes");
            x.iter().zip(y).map(|(p, q)| p - q).collect()
        })
        .collect();
    bootstrap(&diff, resamples, rng_seed)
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

    fn ib_vec() -> Vec<f64> {
        vec![0.1, 0.2, 0.0, 0.1]
    }
}
