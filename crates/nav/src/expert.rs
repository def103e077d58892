//! The expert: habitat-sim's `GreedyGeodesicFollowerImpl` (src/esp/nav/GreedyFollower.cpp),
//! as VLN-CE's `ShortestPathSensor` uses it, ported decision for decision.
//!
//! At each step it simulates the primitives `[LEFT] * n + [FORWARD]` and
//! `[RIGHT] * n + [FORWARD]`, scores each by the geodesic progress of its forward step less
//! costs for turns, collisions and ending near an obstacle, and returns the first action of
//! the best. Habitat's loop is `for (float angle = 0; angle < pi; angle += turn)` in f32; with
//! 15 deg turns the f32 sum after twelve turns is just below pi, so habitat tries n = 0..=12
//! (13 values, 180 deg included), and so does this port, by running the same f32 loop.

use crate::motion::{apply, turn};
use crate::{Action, DistanceField, ExpertConfig, NavError, NavGrid};
use glam::Vec3;
use sasra_scene::Pose;
use std::borrow::Borrow;
use std::collections::VecDeque;

/// What habitat's follower returns, kept for its thrash test (errors included, as habitat
/// pushes `CODES::ERROR` into its history).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Code {
    Error,
    Action(Action),
}

/// A motion primitive: `turns` turns of `turn` (left or right), then one forward step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Primitive {
    pub turn: Action,
    pub turns: usize,
}

impl Primitive {
    /// The primitive's actions in order.
    pub fn actions(&self) -> Vec<Action> {
        let mut a = vec![self.turn; self.turns];
        a.push(Action::MoveForward);
        a
    }
}

/// The expert's decision at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plan {
    /// Within the goal radius.
    Stop,
    /// The best primitive and its reward.
    Primitive { primitive: Primitive, reward: f32 },
}

/// Habitat's greedy geodesic follower for one goal. It keeps the actions it returned, for
/// its thrash guard, so use one per episode (or `reset` it), as habitat resets on a new goal,
/// and ask it at every step from the pose the agent is in, whatever action is then taken
/// (VLN-CE's sensor does so under DAgger).
#[derive(Debug)]
pub struct GreedyFollower<G = std::sync::Arc<NavGrid>, F = std::sync::Arc<DistanceField>> {
    grid: G,
    field: F,
    cfg: ExpertConfig,
    turn_rad: f32,
    history: VecDeque<Code>,
    /// The rest of a committed primitive, next action last.
    committed: Vec<Action>,
}

impl<G: Borrow<NavGrid>, F: Borrow<DistanceField>> GreedyFollower<G, F> {
    /// A follower on `grid` towards `field`'s goal; `grid` and `field` may be references or
    /// `Arc`s.
    pub fn new(grid: G, field: F, cfg: &ExpertConfig) -> Result<Self, NavError> {
        cfg.validate()?;
        Ok(GreedyFollower {
            grid,
            field,
            // As habitat: numpy's f64 deg2rad, handed to C++ as a float.
            turn_rad: (cfg.motion.turn_angle_deg as f64).to_radians() as f32,
            cfg: cfg.clone(),
            history: VecDeque::with_capacity(cfg.thrashing_threshold + 1),
            committed: Vec::new(),
        })
    }

    /// Forgets the actions returned so far.
    pub fn reset(&mut self) {
        self.history.clear();
        self.committed.clear();
    }

    /// The next action from `pose` (habitat's `nextActionAlong`). An infinite geodesic
    /// distance is `Unreachable` and no primitive better than colliding is `NoPrimitive`;
    /// habitat raises `GreedyFollowerError` for both and VLN-CE's sensor answers STOP.
    pub fn next_action(&mut self, pose: &Pose) -> Result<Action, NavError> {
        let result = match self.committed.pop() {
            Some(a) if self.cfg.fix_thrashing => Ok(a),
            _ => self.decide(pose),
        };
        self.record(match result {
            Ok(a) => Code::Action(a),
            Err(_) => Code::Error,
        });
        result
    }

    fn decide(&mut self, pose: &Pose) -> Result<Action, NavError> {
        match self.plan(pose)? {
            Plan::Stop => Ok(Action::Stop),
            Plan::Primitive { primitive, .. } if self.cfg.fix_thrashing && self.is_thrashing() => {
                self.committed = primitive.actions().into_iter().rev().collect();
                Ok(self.committed.pop().unwrap_or(Action::MoveForward))
            }
            Plan::Primitive { primitive, .. } => Ok(primitive.actions()[0]),
        }
    }

    fn record(&mut self, code: Code) {
        self.history.push_back(code);
        while self.history.len() > self.cfg.thrashing_threshold {
            self.history.pop_front();
        }
    }

    /// Habitat's `isThrashing`: the last `thrashing_threshold` actions alternate left and
    /// right.
    fn is_thrashing(&self) -> bool {
        let n = self.cfg.thrashing_threshold;
        if n == 0 || self.history.len() < n {
            return false;
        }
        let turn = |c: &Code| matches!(c, Code::Action(Action::TurnLeft | Action::TurnRight));
        let last = self.history.iter().rev().take(n);
        last.clone().all(turn)
            && last
                .clone()
                .zip(last.skip(1))
                .all(|(later, earlier)| later != earlier)
    }

    /// Habitat's `nextBestPrimAlong`: STOP inside the goal radius, else the best primitive.
    pub fn plan(&self, pose: &Pose) -> Result<Plan, NavError> {
        let geo = self.geodesic_m(pose.position);
        if !geo.is_finite() {
            return Err(NavError::Unreachable {
                position: pose.position,
            });
        }
        if geo < self.cfg.goal_radius_m {
            return Ok(Plan::Stop);
        }
        let mut best: Option<(Primitive, f32)> = None;
        let mut best_reward = -self.cfg.collision_cost;
        let (mut left, mut right) = (*pose, *pose);
        let (mut angle, mut n) = (0.0f32, 0usize);
        while angle < std::f32::consts::PI {
            // At n = 0 both sides are the same pose, so right cannot be strictly better.
            let sides: &[(Action, &Pose)] = if n == 0 {
                &[(Action::TurnLeft, &left)]
            } else {
                &[(Action::TurnLeft, &left), (Action::TurnRight, &right)]
            };
            for &(side, p) in sides {
                let reward = self.reward(p, geo, n);
                if reward > best_reward {
                    best_reward = reward;
                    best = Some((
                        Primitive {
                            turn: side,
                            turns: n,
                        },
                        reward,
                    ));
                }
            }
            if best_reward > self.cfg.good_enough_reward {
                break;
            }
            left = turn(&left, self.cfg.motion.turn_angle_deg);
            right = turn(&right, -self.cfg.motion.turn_angle_deg);
            n += 1;
            angle += self.turn_rad;
        }
        best.map(|(primitive, reward)| Plan::Primitive { primitive, reward })
            .ok_or(NavError::NoPrimitive {
                position: pose.position,
            })
    }

    /// The geodesic distance from `p`, snapped to the navigable space first when it is off
    /// it, as habitat's `findPath` projects its start onto the navmesh.
    fn geodesic_m(&self, p: Vec3) -> f32 {
        let field = self.field.borrow();
        match field.distance(p) {
            d if d.is_finite() => d,
            _ => self
                .grid
                .borrow()
                .snap(p)
                .map_or(f32::INFINITY, |q| field.distance(q)),
        }
    }

    /// Habitat's `computeReward` for a primitive with `turns` turns already applied to `pose`.
    fn reward(&self, pose: &Pose, geo_before: f32, turns: usize) -> f32 {
        let (grid, cfg) = (self.grid.borrow(), &self.cfg);
        let (after, collided) = apply(grid, pose, Action::MoveForward, &cfg.motion);
        let geo_after = self.field.borrow().distance(after.position);
        let near = grid.distance_to_edge_m(after.position) < cfg.close_to_obstacle_m;
        (geo_before - geo_after) / cfg.motion.forward_step_m
            + (-cfg.turn_cost * turns as f32
                - if collided { cfg.collision_cost } else { 0.0 }
                - if near {
                    cfg.close_to_obstacle_cost
                } else {
                    0.0
                })
    }
}

/// How an expert run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum TrajectoryEnd {
    /// The expert said STOP.
    Stopped,
    /// The expert failed; the trajectory ends with the STOP VLN-CE's sensor substitutes.
    Error(NavError),
    /// `max_steps` actions without STOP.
    StepLimit,
}

/// An expert run: `poses[i]` is the pose before `actions[i]`; the last pose is the final one.
#[derive(Clone, Debug, PartialEq)]
pub struct ExpertTrajectory {
    pub actions: Vec<Action>,
    pub poses: Vec<Pose>,
    pub collisions: usize,
    pub end: TrajectoryEnd,
}

/// Runs the expert from `start` until it stops, fails or takes `max_steps` actions (STOP
/// counted, as VLN-CE counts it).
pub fn expert_trajectory(
    grid: &NavGrid,
    field: &DistanceField,
    start: Pose,
    cfg: &ExpertConfig,
    max_steps: usize,
) -> Result<ExpertTrajectory, NavError> {
    let mut follower = GreedyFollower::new(grid, field, cfg)?;
    let mut t = ExpertTrajectory {
        actions: Vec::new(),
        poses: vec![start],
        collisions: 0,
        end: TrajectoryEnd::StepLimit,
    };
    let mut pose = start;
    while t.actions.len() < max_steps {
        let action = match follower.next_action(&pose) {
            Ok(a) => a,
            Err(e) => {
                t.end = TrajectoryEnd::Error(e);
                Action::Stop
            }
        };
        let (next, collided) = apply(grid, &pose, action, &cfg.motion);
        t.collisions += usize::from(collided);
        t.actions.push(action);
        t.poses.push(next);
        pose = next;
        if action == Action::Stop {
            if t.end == TrajectoryEnd::StepLimit {
                t.end = TrajectoryEnd::Stopped;
            }
            break;
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{testhouse, NavConfig};

    fn setup() -> (NavGrid, DistanceField) {
        let grid =
            NavGrid::from_house(&testhouse::open_room(8.0, 8.0), &NavConfig::default()).unwrap();
        let field = grid.distance_field(Vec3::new(4.0, 0.0, 2.0));
        (grid, field)
    }

    fn plan_at(grid: &NavGrid, field: &DistanceField, x: f32, z: f32, yaw_deg: f32) -> Plan {
        let f = GreedyFollower::new(grid, field, &ExpertConfig::default()).unwrap();
        f.plan(&Pose::from_yaw(Vec3::new(x, 0.0, z), yaw_deg.to_radians()))
            .unwrap()
    }

    fn first(plan: Plan) -> (Action, usize) {
        match plan {
            Plan::Primitive { primitive, .. } => (primitive.actions()[0], primitive.turns),
            Plan::Stop => (Action::Stop, 0),
        }
    }

    #[test]
    fn facing_the_goal_goes_forward_at_once() {
        let (grid, field) = setup();
        // The goal is straight ahead (-z): progress 1.0 beats 0.99, the search stops at n = 0.
        let plan = plan_at(&grid, &field, 4.0, 5.0, 0.0);
        let Plan::Primitive { primitive, reward } = plan else {
            panic!("{plan:?}")
        };
        assert_eq!((primitive.turns, primitive.turn), (0, Action::TurnLeft));
        assert!((reward - 1.0).abs() < 1e-4, "{reward}");
    }

    #[test]
    fn turns_towards_the_side_of_the_goal() {
        let (grid, field) = setup();
        // Facing +x (yaw -90 deg) the goal at -z is to the left; facing -x, to the right.
        assert_eq!(
            first(plan_at(&grid, &field, 4.0, 5.0, -90.0)),
            (Action::TurnLeft, 6)
        );
        assert_eq!(
            first(plan_at(&grid, &field, 4.0, 5.0, 90.0)),
            (Action::TurnRight, 6)
        );
    }

    #[test]
    fn habitat_tries_the_half_turn_and_left_wins_ties() {
        let (grid, field) = setup();
        // Goal straight behind: 12 turns (180 deg, reward 1 - 0.15) beat 11 (cos 15 - 0.1375)
        // because habitat's f32 loop reaches n = 12; left and right tie and left wins.
        assert_eq!(
            first(plan_at(&grid, &field, 4.0, 5.0, 180.0)),
            (Action::TurnLeft, 12)
        );
    }

    #[test]
    fn stops_inside_the_goal_radius_and_errs_when_unreachable() {
        let (grid, field) = setup();
        assert_eq!(plan_at(&grid, &field, 4.0, 2.4, 0.0), Plan::Stop);
        // A pose just off the space (inside the radius of the wall) is snapped, as habitat
        // projects onto its navmesh.
        assert!(matches!(
            plan_at(&grid, &field, 4.0, 7.95, 0.0),
            Plan::Primitive { .. }
        ));
        let nowhere = grid.distance_field(Vec3::NAN);
        let mut f = GreedyFollower::new(&grid, &nowhere, &ExpertConfig::default()).unwrap();
        let pose = Pose::from_yaw(Vec3::new(4.0, 0.0, 5.0), 0.0);
        assert!(matches!(
            f.next_action(&pose),
            Err(NavError::Unreachable { .. })
        ));
        let run = expert_trajectory(&grid, &nowhere, pose, &ExpertConfig::default(), 500).unwrap();
        assert_eq!(run.actions, vec![Action::Stop]);
        assert!(matches!(
            run.end,
            TrajectoryEnd::Error(NavError::Unreachable { .. })
        ));
    }

    #[test]
    fn thrashing_commits_to_the_whole_primitive() {
        let (grid, field) = setup();
        let mut f = GreedyFollower::new(&grid, &field, &ExpertConfig::default()).unwrap();
        for k in 0..16 {
            let a = if k % 2 == 0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            f.record(Code::Action(a));
        }
        assert!(f.is_thrashing());
        // Goal behind: the best primitive is 12 lefts and a forward, returned whole whatever
        // the pose passed meanwhile (as habitat pops its queue without looking).
        let pose = Pose::from_yaw(Vec3::new(4.0, 0.0, 5.0), std::f32::consts::PI);
        let got: Vec<Action> = (0..13).map(|_| f.next_action(&pose).unwrap()).collect();
        let mut want = vec![Action::TurnLeft; 12];
        want.push(Action::MoveForward);
        assert_eq!(got, want);
        // Fifteen alternations are not thrashing yet.
        f.reset();
        for k in 0..15 {
            f.record(Code::Action(if k % 2 == 0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }));
        }
        assert!(!f.is_thrashing());
    }
}
