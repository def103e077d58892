//! Habitat's discrete motion: turning in place and moving forward with sliding along walls.
//!
//! A forward step goes through habitat-sim's step filter: the navmesh's `try_step`, Detour's
//! `moveAlongSurface`. That search walks the polygons reachable from the start whose shared
//! edges lie in the circle spanning the step, and ends at the target if it reached it, else at
//! the point of the walls it met that is closest to the target, which is what makes the agent
//! slide. Here the cells are the polygons.

use crate::{MotionConfig, NavGrid};
use glam::{Quat, Vec3};
use sasra_scene::Pose;
use serde::{Deserialize, Serialize};

/// The VLN-CE action space, with Habitat's indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Action {
    Stop = 0,
    MoveForward = 1,
    TurnLeft = 2,
    TurnRight = 3,
}

impl Action {
    /// Every action in index order.
    pub const ALL: [Action; 4] = [
        Action::Stop,
        Action::MoveForward,
        Action::TurnLeft,
        Action::TurnRight,
    ];

    /// The action with Habitat's index `i`.
    ///
    /// ```
    /// use sasra_nav::Action;
    /// assert_eq!(Action::from_index(2), Some(Action::TurnLeft));
    /// assert_eq!(Action::from_index(4), None);
    /// ```
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }

    /// Habitat's index of the action.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Habitat's name of the action (`"MOVE_FORWARD"`).
    pub fn name(self) -> &'static str {
        match self {
            Action::Stop => "STOP",
            Action::MoveForward => "MOVE_FORWARD",
            Action::TurnLeft => "TURN_LEFT",
            Action::TurnRight => "TURN_RIGHT",
        }
    }
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a filtered step ended and whether it was cut short.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    /// The end point, on the navigable space and the floor level.
    pub position: Vec3,
    /// Habitat's test: the squared distance moved, plus 1e-5, is less than the squared
    /// distance asked for.
    pub collided: bool,
}

/// Habitat's collision tolerance on squared distances (`EPS` in `object_controls.py`).
const COLLISION_EPS_M2: f32 = 1e-5;

impl NavGrid {
    /// Moves from `from` towards `to` on the floor plane, sliding along the edge of the
    /// navigable space where the straight move would leave it. The end is always navigable
    /// (a start off the space is first snapped to it, as Detour projects it to its navmesh);
    /// the same input gives the same output.
    ///
    /// ```
    /// use glam::Vec3;
    /// use sasra_nav::{testhouse, NavConfig, NavGrid};
    /// let grid = NavGrid::from_house(&testhouse::open_room(4.0, 3.0), &NavConfig::default()).unwrap();
    /// // Into the west wall at 45 degrees: the centre stops 0.1 m (the radius) from the wall
    /// // at x = 0 and slides along it.
    /// let out = grid.try_step(Vec3::new(0.2, 0.0, 1.5), Vec3::new(0.0, 0.0, 1.3));
    /// assert!(out.collided && grid.is_navigable(out.position));
    /// assert!((out.position.x - 0.1).abs() < 1e-3 && (out.position.z - 1.3).abs() < 1e-3);
    /// ```
    pub fn try_step(&self, from: Vec3, to: Vec3) -> StepOutcome {
        let Some(start) = self.snap(from) else {
            return StepOutcome {
                position: from,
                collided: true,
            };
        };
        let end = if to.x.is_finite() && to.z.is_finite() {
            self.move_along_surface(start, to.x, to.z)
        } else {
            start
        };
        let asked = (to.x - from.x).powi(2) + (to.z - from.z).powi(2);
        let moved = (end.x - from.x).powi(2) + (end.z - from.z).powi(2);
        StepOutcome {
            position: end,
            collided: moved + COLLISION_EPS_M2 < asked,
        }
    }

    /// Detour's `moveAlongSurface` over cells; `start` must be navigable.
    fn move_along_surface(&self, start: Vec3, tx: f32, tz: f32) -> Vec3 {
        if self.segment_clear(start.x, start.z, tx, tz) {
            return Vec3::new(tx, self.floor_y_m(), tz);
        }
        let Some(first) = self.index_of(start) else {
            return start;
        };
        let mut search = SurfaceSearch::new(self, start, tx, tz);
        search.run(first)
    }
}

/// The breadth-first walk of `moveAlongSurface`: cells within the search circle, wall edges
/// scored by their distance to the target.
struct SurfaceSearch<'a> {
    grid: &'a NavGrid,
    target: (f32, f32),
    target_cell: Option<usize>,
    center: (f32, f32),
    radius2: f32,
    visited: Vec<u32>,
    best: Vec3,
    best_d2: f32,
}

/// Cells a single step may visit; Detour bounds its search the same way.
const MAX_VISITED: usize = 4096;

impl<'a> SurfaceSearch<'a> {
    fn new(grid: &'a NavGrid, start: Vec3, tx: f32, tz: f32) -> SurfaceSearch<'a> {
        let half = 0.5 * (tx - start.x).hypot(tz - start.z);
        SurfaceSearch {
            grid,
            target: (tx, tz),
            target_cell: grid.geom().index_of(tx, tz),
            center: (0.5 * (start.x + tx), 0.5 * (start.z + tz)),
            radius2: (half + 0.001).powi(2),
            visited: Vec::with_capacity(64),
            best: start,
            best_d2: f32::INFINITY,
        }
    }

    fn run(&mut self, first: usize) -> Vec3 {
        self.visited.push(first as u32);
        let mut head = 0;
        while head < self.visited.len() {
            let c = self.visited[head] as usize;
            head += 1;
            if Some(c) == self.target_cell {
                return Vec3::new(self.target.0, self.grid.floor_y_m(), self.target.1);
            }
            self.expand(c);
        }
        self.best
    }

    /// Walks through the sides of `c` into navigable cells near the circle, and scores the
    /// sides that are walls.
    fn expand(&mut self, c: usize) {
        let geom = self.grid.geom();
        let [x0, z0, x1, z1] = geom.rect(c);
        let sides = [
            ((x0, z0), (x0, z1)),
            ((x1, z0), (x1, z1)),
            ((x0, z0), (x1, z0)),
            ((x0, z1), (x1, z1)),
        ];
        let neighbours = crate::grid::side_neighbours(c, geom.nx, geom.nz);
        for (side, n) in sides.into_iter().zip(neighbours) {
            match n.filter(|n| self.grid.is_navigable_index(*n)) {
                Some(n) => self.enter(n, side),
                None => self.score_wall(c, side),
            }
        }
    }

    fn enter(&mut self, n: usize, side: ((f32, f32), (f32, f32))) {
        if self.visited.len() >= MAX_VISITED || self.visited.contains(&(n as u32)) {
            return;
        }
        let (_, d2) = closest_on_side(self.center, side);
        if d2 <= self.radius2 {
            self.visited.push(n as u32);
        }
    }

    fn score_wall(&mut self, c: usize, side: ((f32, f32), (f32, f32))) {
        let (q, d2) = closest_on_side(self.target, side);
        if d2 < self.best_d2 {
            self.best_d2 = d2;
            self.best = self.grid.point_in_cell(c, q.0, q.1);
        }
    }
}

/// The point of an axis-aligned cell side nearest to `p`, and its squared distance.
fn closest_on_side(p: (f32, f32), side: ((f32, f32), (f32, f32))) -> ((f32, f32), f32) {
    let ((ax, az), (bx, bz)) = side;
    let q = (
        p.0.clamp(ax.min(bx), ax.max(bx)),
        p.1.clamp(az.min(bz), az.max(bz)),
    );
    (q, (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2))
}

/// The pose after `action`: turns rotate about the agent's up axis by the turn angle (left
/// positive, composed on the local side as Habitat's `rotate_y_local`, then normalised);
/// `MoveForward` steps along the agent's -z through [`NavGrid::try_step`]. Returns the new
/// pose and whether the step collided (never for turns and STOP).
pub fn apply(grid: &NavGrid, pose: &Pose, action: Action, motion: &MotionConfig) -> (Pose, bool) {
    match action {
        Action::Stop => (*pose, false),
        Action::TurnLeft => (turn(pose, motion.turn_angle_deg), false),
        Action::TurnRight => (turn(pose, -motion.turn_angle_deg), false),
        Action::MoveForward => {
            let to = pose.position + pose.rotation * Vec3::NEG_Z * motion.forward_step_m;
            let out = grid.try_step(pose.position, to);
            let moved = Pose {
                position: out.position,
                rotation: pose.rotation,
            };
            (moved, out.collided)
        }
    }
}

pub(crate) fn turn(pose: &Pose, angle_deg: f32) -> Pose {
    Pose {
        position: pose.position,
        rotation: (pose.rotation * Quat::from_rotation_y(angle_deg.to_radians())).normalize(),
    }
}
