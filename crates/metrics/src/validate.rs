//! Input checks, run before any arithmetic.

use crate::dtw::Point;
use crate::MetricsError;

/// A DTW series must be non-empty and finite.
pub(crate) fn check_series(points: &[Point], series: &'static str) -> Result<(), MetricsError> {
    if points.is_empty() {
        return Err(MetricsError::EmptySeries { series });
    }
    check_points(points, series)
}

/// Every coordinate finite.
pub(crate) fn check_points(points: &[Point], field: &'static str) -> Result<(), MetricsError> {
    for (index, p) in points.iter().enumerate() {
        if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
            return Err(MetricsError::NonFinite {
                field,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// Every distance finite and non-negative.
pub(crate) fn check_distances(values: &[f64], field: &'static str) -> Result<(), MetricsError> {
    for (index, &value) in values.iter().enumerate() {
        if !value.is_finite() {
            return Err(MetricsError::NonFinite {
                field,
                index,
                value,
            });
        }
        if value < 0.0 {
            return Err(MetricsError::NegativeDistance {
                field,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// A positive, finite length (`d0`, the success radius).
pub(crate) fn is_positive_finite(value: f64) -> bool {
    value.is_finite() && value > 0.0
}
