//! Navigation for sasra: the navigable space of a scene, geodesic distance fields and
//! shortest paths, Habitat's discrete motion with sliding, and habitat-sim's greedy geodesic
//! follower, the expert that labels every training step.
//!
//! Everything is a grid on one floor level in Habitat's frame (y up; the agent looks along -z
//! at identity rotation). Nothing here depends on rendering or on any tensor framework.
//!
//! ```
//! use glam::Vec3;
//! use sasra_nav::{expert_trajectory, testhouse, Action, ExpertConfig, NavConfig, NavGrid};
//! use sasra_scene::Pose;
//! let grid = NavGrid::from_house(&testhouse::five_rooms(), &NavConfig::default()).unwrap();
//! let field = grid.distance_field(Vec3::new(7.0, 0.0, 7.5));
//! let start = Pose::from_yaw(Vec3::new(1.5, 0.0, 2.5), 0.0);
//! let run = expert_trajectory(&grid, &field, start, &ExpertConfig::default(), 500).unwrap();
//! assert_eq!(run.actions.last(), Some(&Action::Stop));
//! assert!(field.distance(run.poses.last().unwrap().position) < 0.5);
//! ```

mod bench;
mod cache;
mod cells;
mod config;
mod edt;
mod error;
mod expert;
mod field;
mod grid;
mod motion;
pub mod navmesh;
mod path;
pub mod testhouse;

pub use bench::{bench_expert, bench_nav, ExpertBenchReport, NavBenchReport};
pub use cache::{CacheStats, GeodesicCache};
pub use cells::GridGeom;
pub use config::{ExpertConfig, MotionConfig, NavConfig};
pub use error::NavError;
pub use expert::{
    expert_trajectory, ExpertTrajectory, GreedyFollower, Plan, Primitive, TrajectoryEnd,
};
pub use field::DistanceField;
pub use grid::{CellKind, NavGrid};
pub use motion::{apply, Action, StepOutcome};
pub use path::path_length_m;
