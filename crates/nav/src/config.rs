//! The knobs of navigation: the agent's body and the grid (`NavConfig`), its motion
//! (`MotionConfig`) and the expert's costs (`ExpertConfig`). Defaults are VLN-CE's R2R task
//! values and habitat-sim's constants, so a default run means what a Habitat run means.

use crate::NavError;
use serde::{Deserialize, Serialize};

/// How the navigable space is built from a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// Side of one grid cell (m). 0.05 m keeps the boundary error well under the agent radius.
    pub cell_size_m: f32,
    /// The agent's radius (m); the free space is shrunk by it (VLN-CE: 0.1 m).
    pub agent_radius_m: f32,
    /// The agent's height (m); geometry above it does not block (VLN-CE: 1.5 m).
    pub agent_height_m: f32,
    /// The highest step the agent climbs (m); geometry below it does not block and surfaces
    /// within it of the floor count as floor (Habitat's navmesh `agent_max_climb`: 0.2 m).
    pub step_height_m: f32,
    /// The steepest triangle still walked on (deg) when building from a mesh (Habitat: 45).
    pub max_slope_deg: f32,
    /// Empty cells around the floor (at least 1), so the grid's edge is never navigable.
    pub margin_cells: usize,
    /// The most cells a grid may have, so a broken or huge mesh fails instead of exhausting
    /// memory.
    pub max_cells: usize,
}

impl Default for NavConfig {
    fn default() -> Self {
        NavConfig {
            cell_size_m: 0.05,
            agent_radius_m: 0.1,
            agent_height_m: 1.5,
            step_height_m: 0.2,
            max_slope_deg: 45.0,
            margin_cells: 4,
            max_cells: 40_000_000,
        }
    }
}

impl NavConfig {
    /// Refuses values that would make the grid meaningless (non-positive sizes, NaN).
    pub fn validate(&self) -> Result<(), NavError> {
        positive("cell_size_m", self.cell_size_m)?;
        non_negative("agent_radius_m", self.agent_radius_m)?;
        non_negative("step_height_m", self.step_height_m)?;
        if !self.agent_height_m.is_finite() || self.agent_height_m <= self.step_height_m {
            return Err(invalid(
                "agent_height_m",
                self.agent_height_m,
                "must be finite and above step_height_m",
            ));
        }
        if self.margin_cells == 0 {
            return Err(invalid("margin_cells", 0.0, "must be at least 1"));
        }
        if !(0.0..90.0).contains(&self.max_slope_deg) {
            return Err(invalid(
                "max_slope_deg",
                self.max_slope_deg,
                "must be in [0, 90)",
            ));
        }
        Ok(())
    }
}

/// The agent's discrete motion (VLN-CE: forward 0.25 m, turns of 15 deg).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionConfig {
    /// Distance of one `MoveForward` (m).
    pub forward_step_m: f32,
    /// Angle of one `TurnLeft` or `TurnRight` (deg).
    pub turn_angle_deg: f32,
}

impl Default for MotionConfig {
    fn default() -> Self {
        MotionConfig {
            forward_step_m: 0.25,
            turn_angle_deg: 15.0,
        }
    }
}

impl MotionConfig {
    /// Refuses a non-positive step or turn: the expert's search over turns needs a positive turn
    /// to end.
    pub fn validate(&self) -> Result<(), NavError> {
        positive("forward_step_m", self.forward_step_m)?;
        positive("turn_angle_deg", self.turn_angle_deg)?;
        if self.turn_angle_deg > 180.0 {
            return Err(invalid(
                "turn_angle_deg",
                self.turn_angle_deg,
                "must be at most 180",
            ));
        }
        Ok(())
    }
}

/// The greedy geodesic expert's parameters: habitat-sim's `GreedyGeodesicFollowerImpl`
/// constants, with VLN-CE's goal radius.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExpertConfig {
    /// The expert says STOP once the geodesic distance is below this (m; VLN-CE's
    /// `ShortestPathSensor` uses 0.5).
    pub goal_radius_m: f32,
    /// Penalty of a primitive whose forward step collided; also the reward to beat
    /// (habitat: 0.25).
    pub collision_cost: f32,
    /// Penalty per turn in a primitive, so shorter primitives win (habitat: 0.0125).
    pub turn_cost: f32,
    /// Ending closer than this to the navigable space's edge costs `close_to_obstacle_cost`
    /// (m; habitat: 0.2).
    pub close_to_obstacle_m: f32,
    /// See `close_to_obstacle_m` (habitat: 0.05).
    pub close_to_obstacle_cost: f32,
    /// A primitive with a reward above this ends the search (habitat: 0.99).
    pub good_enough_reward: f32,
    /// Commit to a whole primitive when the last `thrashing_threshold` actions alternate
    /// left and right (habitat: on).
    pub fix_thrashing: bool,
    /// See `fix_thrashing` (habitat: 16).
    pub thrashing_threshold: usize,
    /// The motion the expert plans with; must be the environment's.
    pub motion: MotionConfig,
}

impl Default for ExpertConfig {
    fn default() -> Self {
        ExpertConfig {
            goal_radius_m: 0.5,
            collision_cost: 0.25,
            turn_cost: 0.0125,
            close_to_obstacle_m: 0.2,
            close_to_obstacle_cost: 0.05,
            good_enough_reward: 0.99,
            fix_thrashing: true,
            thrashing_threshold: 16,
            motion: MotionConfig::default(),
        }
    }
}

impl ExpertConfig {
    /// Checks the motion and the goal radius.
    pub fn validate(&self) -> Result<(), NavError> {
        self.motion.validate()?;
        non_negative("goal_radius_m", self.goal_radius_m)
    }
}

fn invalid(field: &'static str, value: f32, reason: &'static str) -> NavError {
    NavError::InvalidConfig {
        field,
        value,
        reason,
    }
}

fn positive(field: &'static str, value: f32) -> Result<(), NavError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "must be finite and positive"))
    }
}

fn non_negative(field: &'static str, value: f32) -> Result<(), NavError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "must be finite and not negative"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_vlnce() {
        let c = NavConfig::default();
        assert_eq!((c.agent_radius_m, c.agent_height_m), (0.1, 1.5));
        assert!(c.validate().is_ok());
        assert!(ExpertConfig::default().validate().is_ok());
    }

    #[test]
    fn bad_values_are_refused() {
        let c = NavConfig {
            cell_size_m: f32::NAN,
            ..NavConfig::default()
        };
        assert!(c.validate().is_err());
        let m = MotionConfig {
            turn_angle_deg: 0.0,
            ..MotionConfig::default()
        };
        assert!(m.validate().is_err());
    }
}
