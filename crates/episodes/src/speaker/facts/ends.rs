//! How the route starts and where it ends.

use super::geom::{closest_pass, floor_distance, heading_at, nearest_on, wall_gaps, Side};
use super::landmarks::{only_as_part, relation, spot, LANDMARK_M, RELATED_M};
use super::{room_type, unnamed, Goal, Scene, Start};
use crate::speaker::look::Look;
use crate::speaker::turn::heading_change_deg;
use crate::PathSample;
use glam::Vec3;
use sasra_scene::{Aabb, Class, Object};

/// Objects closer than this to the goal point (m) are beside the agent when it stops.
const BESIDE_M: f32 = 1.0;
/// An object this close ahead of the start (m) is what the agent faces.
const FACING_M: f32 = 1.8;
/// An object this close behind the start or the stop (m) is at the agent's back.
const BEHIND_M: f32 = 1.0;
/// A stopping point this far from every wall (m) is in the middle of the room.
const MIDDLE_M: f32 = 1.0;

/// Named objects in the room of `at`, other than the goal's class, nearest first, with their
/// distance and side seen from `at` facing `heading`.
fn around<'a>(
    scene: &'a Scene,
    path: &PathSample,
    at: Vec3,
    heading: Vec3,
) -> Vec<(&'a Object, &'a Look, f32, Option<Side>)> {
    let goal_class = scene.house.object(path.goal_object).map(|o| o.class);
    let room = scene.house.room_at(at.x, at.z).map(|r| r.id);
    let mut out: Vec<_> = scene
        .named
        .iter()
        .filter(|(o, l)| {
            Some(o.room) == room
                && Some(o.class) != goal_class
                && !only_as_part(o.class)
                && !l.overhead
        })
        .map(|(o, l)| {
            let d = floor_distance(&o.aabb, at);
            (*o, l, d, Side::of(at, heading, nearest_on(&o.aabb, at)))
        })
        .collect();
    out.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.instance.cmp(&b.0.instance)));
    out
}

/// What the agent faces and has behind it at the start, before it turns.
pub(super) fn start(scene: &Scene, path: &PathSample) -> Start {
    let at = path.start.position;
    let near = around(scene, path, at, path.start.forward());
    let first = |side: Side, reach: f32| {
        near.iter()
            .find(|(_, _, d, s)| *s == Some(side) && *d < reach)
            .map(|(_, l, _, _)| (*l).clone())
    };
    Start {
        facing: first(Side::Ahead, FACING_M),
        behind: first(Side::Behind, BEHIND_M),
    }
}

/// The goal: its object, where it is when the agent stops, and what else is there.
pub(super) fn goal(scene: &Scene, path: &PathSample) -> Goal {
    let house = scene.house;
    let object = house.object(path.goal_object);
    let room = object.map_or(sasra_scene::RoomType::Hallway, |o| room_type(house, o.room));
    let look = object
        .and_then(|o| scene.look(o.instance).cloned())
        .unwrap_or_else(unnamed);
    let locs = &path.locations;
    let last = locs.len().saturating_sub(1);
    let end = locs.last().copied().unwrap_or(path.goal);
    let heading = heading_at(path, last);
    let Some(o) = object else {
        return Goal {
            look,
            room,
            side: None,
            spot: None,
            rel: None,
            beside: Vec::new(),
            behind: None,
            between: None,
            foot_of_bed: false,
            head_of_bed: false,
            middle: false,
            passed_alike: 0,
        };
    };
    let beside_end = |a: &Aabb| floor_distance(a, end) < RELATED_M;
    let near: Vec<_> = around(scene, path, end, heading)
        .into_iter()
        .filter(|(_, _, d, _)| *d < BESIDE_M)
        .collect();
    let to_goal = nearest_on(&o.aabb, end) - end;
    let between = near
        .iter()
        .find(|(x, _, _, _)| {
            let to_x = nearest_on(&x.aabb, end) - end;
            to_goal.length() > 0.05
                && to_x.length() > 0.05
                && heading_change_deg(to_goal, to_x).abs() > 130.0
        })
        .map(|(_, l, _, _)| (*l).clone());
    let middle = house.rooms.get(o.room).is_some_and(|r| {
        wall_gaps(&r.rect, &sasra_scene::Aabb::from_corners(end, end))
            .iter()
            .all(|g| *g > MIDDLE_M)
    });
    Goal {
        side: Side::of(end, heading, nearest_on(&o.aabb, end)),
        spot: spot(house, o.room, &o.aabb, &look, &beside_end),
        rel: relation(scene, o, &beside_end),
        beside: near
            .iter()
            .filter_map(|(_, l, _, s)| s.filter(|s| s.is_lateral()).map(|s| ((*l).clone(), s)))
            .take(2)
            .collect(),
        behind: near
            .iter()
            .find(|(_, _, d, s)| *s == Some(Side::Behind) && *d < BEHIND_M)
            .map(|(_, l, _, _)| (*l).clone()),
        between,
        foot_of_bed: o.class == Class::BED && past_foot(scene, o, end),
        head_of_bed: o.class == Class::BED && beside_head(scene, o, end),
        middle,
        passed_alike: passed_alike(scene, path, o),
        look,
        room,
    }
}

/// How many other objects called what the goal is called the route passes (within
/// [`LANDMARK_M`]) before it passes the goal object.
fn passed_alike(scene: &Scene, path: &PathSample, goal: &Object) -> usize {
    let locs = &path.locations;
    let (Some(at), Some(names)) = (
        closest_pass(locs, &goal.aabb, LANDMARK_M),
        scene.look(goal.instance).map(|l| l.names),
    ) else {
        return 0;
    };
    // Called by the same names: a kettle is not the second fridge.
    scene
        .named
        .iter()
        .filter(|(o, l)| l.names == names && o.instance != goal.instance)
        .filter_map(|(o, _)| closest_pass(locs, &o.aabb, LANDMARK_M))
        .filter(|i| *i < at)
        .count()
}

/// A bed seen along its long side: where `p` is along it from the head end (0) to the foot
/// end (1), and whether `p` is within its width. `None` without a headboard (its tallest
/// solid).
fn along_bed(scene: &Scene, bed: &Object, p: Vec3) -> Option<(f32, bool)> {
    let head = scene
        .solids_of(bed.instance)
        .iter()
        .max_by(|a, b| a.aabb.max.y.total_cmp(&b.aabb.max.y))?;
    let (b, h) = (bed.aabb, head.aabb.center());
    let s = b.size();
    let (along, lo, len, across, a0, a1, head_lo) = if s.z >= s.x {
        (p.z, b.min.z, s.z, p.x, b.min.x, b.max.x, h.z < b.center().z)
    } else {
        (p.x, b.min.x, s.x, p.z, b.min.z, b.max.z, h.x < b.center().x)
    };
    let t = (along - lo) / len.max(1e-3);
    let t = if head_lo { t } else { 1.0 - t };
    Some((t, across >= a0 - 0.2 && across <= a1 + 0.2))
}

/// Whether `p` lies beyond the foot of a bed, within its width.
fn past_foot(scene: &Scene, bed: &Object, p: Vec3) -> bool {
    along_bed(scene, bed, p).is_some_and(|(t, within)| t > 1.0 && within)
}

/// Whether `p` is beside the head end of a bed: in its first third, to one side.
fn beside_head(scene: &Scene, bed: &Object, p: Vec3) -> bool {
    along_bed(scene, bed, p).is_some_and(|(t, within)| (0.0..0.33).contains(&t) && !within)
}
