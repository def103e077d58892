//! The mean over episodes, VLN-CE's stats JSON.

use serde::{Deserialize, Serialize};

use crate::{EpisodeMetrics, MetricsError};

/// The mean of each metric over the episodes, under the metrics' own keys in their declared
/// order (serde keeps it), plus how many episodes were averaged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aggregate {
    /// Each metric's mean (SR and OS are rates).
    #[serde(flatten)]
    pub mean: EpisodeMetrics,
    /// How many episodes were averaged.
    pub num_episodes: usize,
}

/// VLN-CE's `sum(v[k] for v in stats_episodes.values()) / num_episodes`, summed in order.
///
/// ```
/// use sasra_metrics::{aggregate, EpisodeMetrics};
/// let m = EpisodeMetrics {
///     distance_to_goal: 1.0, success: 1.0, spl: 0.5, ndtw: 0.8, sdtw: 0.8,
///     path_length: 4.0, oracle_success: 1.0, steps_taken: 20.0,
/// };
/// let failed = EpisodeMetrics { success: 0.0, spl: 0.0, sdtw: 0.0, ..m };
/// let mean = aggregate(&[m, failed]).unwrap();
/// assert_eq!((mean.mean.success, mean.mean.spl, mean.num_episodes), (0.5, 0.25, 2));
/// ```
pub fn aggregate(episodes: &[EpisodeMetrics]) -> Result<Aggregate, MetricsError> {
    if episodes.is_empty() {
        return Err(MetricsError::NoEpisodes);
    }
    let mut sums = [0.0; EpisodeMetrics::COUNT];
    for m in episodes {
        for (sum, v) in sums.iter_mut().zip(m.values()) {
            *sum += v;
        }
    }
    Ok(Aggregate {
        mean: EpisodeMetrics::from_values(sums.map(|s| s / episodes.len() as f64)),
        num_episodes: episodes.len(),
    })
}
