//! The mean over episodes, VLN-CE's stats JSON.

use serde::{Deserialize, Serialize};

use crate::{EpisodeMetrics, MetricsError};

/// The mean of each metric over the episodes, in the order the fields are declared (serde keeps
/// it), plus how many episodes were averaged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aggregate {
    /// Mean NE, metres.
    pub distance_to_goal: f64,
    /// SR.
    pub success: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Mean nDTW.
    pub ndtw: f64,
    /// Mean SDTW.
    pub sdtw: f64,
    /// Mean TL, metres.
    pub path_length: f64,
    /// OS rate.
    pub oracle_success: f64,
    /// Mean actions per episode.
    pub steps_taken: f64,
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
/// assert_eq!((mean.success, mean.spl, mean.num_episodes), (0.5, 0.25, 2));
/// ```
pub fn aggregate(episodes: &[EpisodeMetrics]) -> Result<Aggregate, MetricsError> {
    if episodes.is_empty() {
        return Err(MetricsError::NoEpisodes);
    }
    let mean = |f: fn(&EpisodeMetrics) -> f64| {
        episodes.iter().map(f).fold(0.0, |sum, v| sum + v) / episodes.len() as f64
    };
    Ok(Aggregate {
        distance_to_goal: mean(|m| m.distance_to_goal),
        success: mean(|m| m.success),
        spl: mean(|m| m.spl),
        ndtw: mean(|m| m.ndtw),
        sdtw: mean(|m| m.sdtw),
        path_length: mean(|m| m.path_length),
        oracle_success: mean(|m| m.oracle_success),
        steps_taken: mean(|m| m.steps_taken),
        num_episodes: episodes.len(),
    })
}
