//! One episode's metrics, as VLN-CE's `habitat_extensions/measures.py` and habitat's
//! `tasks/nav/nav.py` compute them at the end of an episode.

use serde::{Deserialize, Serialize};

use crate::dtw::{dtw, euclidean_distance, fastdtw, Point};
use crate::dtw_cython::fastdtw_compiled;
use crate::validate::{check_distances, check_points, is_positive_finite};
use crate::MetricsError;

/// What an episode left behind, in plain numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeTrace {
    /// The agent's position after reset and after every action: `steps_taken + 1` points.
    pub positions: Vec<Point>,
    /// The geodesic distance to the goal at each of `positions`, metres.
    pub distance_to_goal_m: Vec<f64>,
    /// Whether the last action was STOP.
    pub stopped: bool,
}

/// How DTW is computed for nDTW.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DtwMode {
    /// fastdtw 0.3.4 with this radius (VLN-CE's default, `TASK.NDTW.FDTW: True`, radius 1).
    Fast {
        /// Neighbourhood radius when refining the coarse path.
        radius: usize,
    },
    /// fastdtw 0.3.4's compiled module (`fastdtw._fastdtw`) with this radius: what
    /// `from fastdtw import fastdtw` runs where the C++ extension built at install time. It
    /// breaks ties differently from the pure-Python module and so differs on some paths.
    FastCompiled {
        /// Neighbourhood radius when refining the coarse path.
        radius: usize,
    },
    /// Exact DTW (VLN-CE's `FDTW: False`).
    Exact,
}

impl Default for DtwMode {
    fn default() -> Self {
        DtwMode::Fast { radius: 1 }
    }
}

/// The metric settings, VLN-CE's R2R values by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricsConfig {
    /// Success, oracle success and the nDTW normaliser use this radius (`SUCCESS_DISTANCE`).
    pub success_distance_m: f64,
    /// The DTW used by nDTW.
    pub dtw: DtwMode,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        MetricsConfig {
            success_distance_m: 3.0,
            dtw: DtwMode::default(),
        }
    }
}

/// Declares [`EpisodeMetrics`] from the one list of metrics, with the conversions to and from
/// an array in the same order, so that adding a metric is one line here (and its computation in
/// [`episode_metrics`]): the mean of [`crate::aggregate`], the per-episode lines of evaluation
/// and every JSON key follow.
macro_rules! declare_metrics {
    ($($(#[doc = $doc:literal])* $name:ident,)*) => {
        /// One episode's metrics under VLN-CE's keys. Booleans are `0.0`/`1.0` and
        /// `steps_taken` is a float, as VLN-CE's measures hold them, so per-episode and mean
        /// JSON read the same as VLN-CE's.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct EpisodeMetrics {
            $($(#[doc = $doc])* pub $name: f64,)*
        }

        impl EpisodeMetrics {
            /// How many metrics there are.
            pub const COUNT: usize = [$(stringify!($name)),*].len();
            /// Their JSON keys, in declaration order.
            pub const KEYS: [&'static str; Self::COUNT] = [$(stringify!($name)),*];

            /// Every metric, in declaration order.
            pub fn values(&self) -> [f64; Self::COUNT] {
                [$(self.$name),*]
            }

            /// The metrics from [`EpisodeMetrics::values`]' order.
            pub fn from_values(values: [f64; Self::COUNT]) -> EpisodeMetrics {
                let [$($name),*] = values;
                EpisodeMetrics { $($name),* }
            }
        }
    };
}

declare_metrics! {
    /// NE: the geodesic distance to the goal at the end, metres.
    distance_to_goal,
    /// SR: 1 if the agent called STOP with `distance_to_goal < success_distance_m`.
    success,
    /// SPL: `success * d0 / max(d0, path_length)`.
    spl,
    /// nDTW: `exp(-DTW(agent, gt) / (len(gt) * success_distance_m))`.
    ndtw,
    /// SDTW: `success * ndtw`.
    sdtw,
    /// TL: the sum of Euclidean steps between consecutive positions, metres.
    path_length,
    /// OS: 1 if `distance_to_goal < success_distance_m` at any position, reset included.
    oracle_success,
    /// Actions taken, STOP included.
    steps_taken,
}

/// Computes VLN-CE's metrics for one episode.
///
/// `gt_locations` is the episode's dense expert path (`{split}_gt.json`'s `locations`) and `d0`
/// the geodesic start-goal distance (habitat's SPL takes `DistanceToGoal` at reset).
///
/// ```
/// use sasra_metrics::{episode_metrics, EpisodeTrace, MetricsConfig};
/// let trace = EpisodeTrace {
///     positions: vec![[0.0, 0.0, 0.0], [0.0, 0.0, -0.25], [0.0, 0.0, -0.25]],
///     distance_to_goal_m: vec![3.2, 2.95, 2.95],
///     stopped: true,
/// };
/// let gt = [[0.0, 0.0, 0.0], [0.0, 0.0, -0.25]];
/// let m = episode_metrics(&trace, &gt, 3.2, &MetricsConfig::default()).unwrap();
/// assert_eq!((m.success, m.path_length, m.steps_taken, m.ndtw), (1.0, 0.25, 2.0, 1.0));
/// ```
pub fn episode_metrics(
    trace: &EpisodeTrace,
    gt_locations: &[Point],
    d0: f64,
    config: &MetricsConfig,
) -> Result<EpisodeMetrics, MetricsError> {
    validate(trace, gt_locations, d0, config)?;
    let radius = config.success_distance_m;
    let distance_to_goal = *trace
        .distance_to_goal_m
        .last()
        .ok_or(MetricsError::EmptyTrace)?;
    let success = indicator(trace.stopped && distance_to_goal < radius);
    let path_length = path_length(&trace.positions);
    let ndtw = ndtw(&trace.positions, gt_locations, config)?;
    Ok(EpisodeMetrics {
        distance_to_goal,
        success,
        spl: success * (d0 / d0.max(path_length)),
        ndtw,
        sdtw: success * ndtw,
        path_length,
        oracle_success: indicator(trace.distance_to_goal_m.iter().any(|&d| d < radius)),
        steps_taken: (trace.positions.len() - 1) as f64,
    })
}

fn validate(
    trace: &EpisodeTrace,
    gt_locations: &[Point],
    d0: f64,
    config: &MetricsConfig,
) -> Result<(), MetricsError> {
    if trace.positions.is_empty() {
        return Err(MetricsError::EmptyTrace);
    }
    if trace.positions.len() != trace.distance_to_goal_m.len() {
        return Err(MetricsError::LengthMismatch {
            positions: trace.positions.len(),
            distances: trace.distance_to_goal_m.len(),
        });
    }
    if gt_locations.is_empty() {
        return Err(MetricsError::EmptyGroundTruth);
    }
    if !is_positive_finite(d0) {
        return Err(MetricsError::InvalidStartDistance { value: d0 });
    }
    if !is_positive_finite(config.success_distance_m) {
        return Err(MetricsError::InvalidSuccessDistance {
            value: config.success_distance_m,
        });
    }
    check_points(&trace.positions, "positions")?;
    check_points(gt_locations, "gt_locations")?;
    check_distances(&trace.distance_to_goal_m, "distance_to_goal_m")
}

fn indicator(condition: bool) -> f64 {
    if condition {
        1.0
    } else {
        0.0
    }
}

/// VLN-CE's `PathLength`: from reset, add the Euclidean step after every action.
pub fn path_length(positions: &[Point]) -> f64 {
    positions
        .windows(2)
        .map(|w| euclidean_distance(&w[1], &w[0]))
        .sum()
}

/// VLN-CE's `NDTW.locations`: the start, then a point only when the position differs exactly
/// (`current_position == self.locations[-1]` on the raw lists; turns add nothing).
pub fn distinct_locations(positions: &[Point]) -> Vec<Point> {
    let mut locations: Vec<Point> = Vec::with_capacity(positions.len());
    for p in positions {
        if locations.last() != Some(p) {
            locations.push(*p);
        }
    }
    locations
}

/// VLN-CE's `NDTW`: `exp(-DTW(locations, gt) / (len(gt) * SUCCESS_DISTANCE))`.
fn ndtw(positions: &[Point], gt: &[Point], config: &MetricsConfig) -> Result<f64, MetricsError> {
    let locations = distinct_locations(positions);
    let distance = match config.dtw {
        DtwMode::Fast { radius } => fastdtw(&locations, gt, radius)?,
        DtwMode::FastCompiled { radius } => fastdtw_compiled(&locations, gt, radius)?,
        DtwMode::Exact => dtw(&locations, gt)?,
    };
    Ok((-distance / (gt.len() as f64 * config.success_distance_m)).exp())
}
