//! VLN-CE's episode metrics, computed exactly as VLN-CE computes them, from plain numbers.
//!
//! - NE (`distance_to_goal`): the geodesic distance to the goal at the end.
//! - SR (`success`): STOP was called and NE < 3.0 m (strict).
//! - SPL (`spl`): SR * d0 / max(d0, TL).
//! - TL (`path_length`): the sum of Euclidean steps from reset.
//! - OS (`oracle_success`): the geodesic distance was < 3.0 m at some position, reset included.
//! - nDTW (`ndtw`): exp(-DTW(agent, gt) / (|gt| * 3.0)) with fastdtw 0.3.4, radius 1.
//! - SDTW (`sdtw`): SR * nDTW.
//! - `steps_taken`: every action, STOP included.
//!
//! fastdtw 0.3.4 ships two modules that disagree on some inputs: the pure-Python `fastdtw.py`
//! ([`fastdtw`], the default) and the compiled `_fastdtw.pyx` ([`fastdtw_compiled`]), which
//! `import fastdtw` prefers when its C++ extension built. Both are ported and tested against
//! the real package; [`DtwMode`] picks one.
//!
//! Nothing here depends on another sasra crate: the environment hands over an [`EpisodeTrace`].

mod aggregate;
mod dtw;
mod dtw_cython;
mod episode;
mod error;
mod validate;

pub use aggregate::{aggregate, Aggregate};
pub use dtw::{
    dtw, dtw_with_path, euclidean_distance, fastdtw, fastdtw_with_path, DtwResult, Point,
};
pub use dtw_cython::{fastdtw_compiled, fastdtw_compiled_with_path};
pub use episode::{
    distinct_locations, episode_metrics, path_length, DtwMode, EpisodeMetrics, EpisodeTrace,
    MetricsConfig,
};
pub use error::MetricsError;
