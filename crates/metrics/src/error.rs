//! The crate's one error type.

use thiserror::Error;

/// Why a metric could not be computed. Every input is checked before any arithmetic, so a bad
/// trace is reported here rather than as a NaN in a results file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MetricsError {
    /// A DTW input series has no points.
    #[error("the {series} series is empty; DTW needs at least one point on each side")]
    EmptySeries {
        /// Which series: `x` (the agent's) or `y` (the reference).
        series: &'static str,
    },
    /// A coordinate or distance is NaN or infinite.
    #[error("{field}[{index}] is {value}, but every value must be finite")]
    NonFinite {
        /// The input that holds the value.
        field: &'static str,
        /// Its index in that input.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A distance that must be non-negative is negative.
    #[error("{field}[{index}] is {value} m, but a distance cannot be negative")]
    NegativeDistance {
        /// The input that holds the value.
        field: &'static str,
        /// Its index in that input.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The trace has no positions (it needs at least the one after reset).
    #[error("the episode trace has no positions; it needs the position after reset at least")]
    EmptyTrace,
    /// The ground-truth `locations` list is empty.
    #[error("the ground-truth locations are empty; nDTW needs at least one point")]
    EmptyGroundTruth,
    /// `positions` and `distance_to_goal_m` differ in length.
    #[error(
        "the trace has {positions} positions but {distances} distances to goal; \
         they must be one per position"
    )]
    LengthMismatch {
        /// `positions.len()`.
        positions: usize,
        /// `distance_to_goal_m.len()`.
        distances: usize,
    },
    /// The start-goal geodesic distance is not a positive finite number.
    #[error("the start-goal distance d0 is {value} m; it must be positive and finite")]
    InvalidStartDistance {
        /// The offending value.
        value: f64,
    },
    /// The success radius is not a positive finite number.
    #[error("success_distance_m is {value}; it must be positive and finite")]
    InvalidSuccessDistance {
        /// The offending value.
        value: f64,
    },
    /// The fastdtw window does not connect the two ends (fastdtw 0.3.4 raises there too; it
    /// happens with radius 0).
    #[error(
        "the fastdtw window with radius {radius} does not reach the last cell \
         ({len_x} x {len_y}); fastdtw 0.3.4 fails here too: use radius >= 1"
    )]
    Unreachable {
        /// The radius used.
        radius: usize,
        /// Length of the first series at the failing level.
        len_x: usize,
        /// Length of the second series at the failing level.
        len_y: usize,
    },
    /// `aggregate` was given no episodes.
    #[error("no episodes to aggregate")]
    NoEpisodes,
}
