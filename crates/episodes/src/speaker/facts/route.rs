//! The route room by room: the legs, their turns and the doorways between them.

use super::geom::{floor_distance, near_short_end, nearest_index, passed_at, travel_at, Side};
use super::landmarks::{only_as_part, RELATED_M, SAME_PLACE};
use super::{Event, Exit, Leg, Scene, TurnFact};
use crate::speaker::look::{colour_name, Look};
use crate::speaker::phrases;
use crate::speaker::turn::{heading_change_deg, Turn};
use crate::PathSample;
use glam::Vec3;
use sasra_scene::{Class, Door, House, Room, RoomType};

/// Doorways whose centre the route passes closer than this (m) are doorways it walks by.
const DOOR_PASSED_M: f32 = 2.0;
/// How far back from a doorway (route locations, 0.25 m each) its side is judged.
const DOOR_LOOKBACK: usize = 8;
/// A turn this close to a short end wall (m) is at the end of the room.
const END_M: f32 = 1.2;
/// A turn within this many route locations of entering a room is made on entering it.
const ENTERING: usize = 4;

/// The rooms the route goes through, in order.
pub(super) fn legs(house: &House, locations: &[Vec3]) -> Vec<Leg> {
    let mut legs: Vec<Leg> = Vec::new();
    for (i, p) in locations.iter().enumerate() {
        match house.room_at(p.x, p.z) {
            Some(room) if legs.last().map(|l| l.room_id) != Some(room.id) => {
                legs.push(new_leg(house, room, i));
            }
            _ => {}
        }
        if let Some(l) = legs.last_mut() {
            l.last = i;
        }
    }
    for leg in &mut legs {
        let room = house.rooms.get(leg.room_id);
        leg.whole = room.is_some_and(|r| goes_along(r, &locations[leg.first..=leg.last]));
        leg.floor = room.and_then(|r| floor_colour(house, r)).unwrap_or(&[]);
    }
    if legs.is_empty() {
        legs.push(Leg {
            room: RoomType::Hallway,
            room_words: Vec::new(),
            events: Vec::new(),
            exit: None,
            first: 0,
            last: locations.len().saturating_sub(1),
            whole: false,
            pictures: 0,
            floor: &[],
            room_id: usize::MAX,
        });
    }
    legs
}

fn new_leg(house: &House, room: &Room, first: usize) -> Leg {
    Leg {
        room: room.room_type,
        room_words: room_words(house, room),
        events: Vec::new(),
        exit: None,
        first,
        last: first,
        whole: false,
        pictures: 0,
        floor: &[],
        room_id: room.id,
    }
}

/// Size words true of a room: small and large by floor area, long and narrow for hallways,
/// square, empty, and the largest or smallest of the house's rooms.
fn room_words(house: &House, room: &Room) -> Vec<&'static str> {
    let r = &room.rect;
    let (long, short) = (r.width().max(r.depth()), r.width().min(r.depth()));
    let mut out = Vec::new();
    if room.room_type == RoomType::Hallway {
        if long >= 4.0 && long >= 3.0 * short {
            out.push(phrases::LONG_HALL);
        }
        if short <= 1.6 {
            out.push(phrases::NARROW_HALL);
        }
    } else {
        if r.area() < 8.0 {
            out.extend(phrases::SMALL_ROOM);
        } else if r.area() > 20.0 {
            out.extend(phrases::LARGE_ROOM);
        }
        if long < 1.12 * short {
            out.push(phrases::SQUARE_ROOM);
        }
    }
    // Nothing in it but lamps, trim and the odd trinket.
    let furnished = house.objects.iter().any(|o| {
        o.room == room.id
            && !matches!(
                o.class,
                Class::DOOR | Class::LIGHTING | Class::OBJECTS | Class::CURTAIN
            )
    });
    if !furnished {
        out.push(phrases::EMPTY_ROOM);
    }
    let rooms = house
        .rooms
        .iter()
        .filter(|x| x.room_type != RoomType::Hallway);
    let areas: Vec<f32> = rooms.map(|x| x.rect.area()).collect();
    if room.room_type != RoomType::Hallway && areas.len() >= 3 {
        let a = r.area();
        if areas.iter().all(|x| *x <= a) {
            out.push(phrases::LARGEST_ROOM);
        } else if areas.iter().all(|x| *x >= a) {
            out.push(phrases::SMALLEST_ROOM);
        }
    }
    out
}

/// The colour of the room's floor: of the floor solid under its centre.
fn floor_colour(house: &House, room: &Room) -> Option<&'static [&'static str]> {
    let (x, z) = room.rect.center();
    house
        .solids
        .iter()
        .filter(|s| s.class == Class::FLOOR)
        .find(|s| s.aabb.min.x <= x && x <= s.aabb.max.x && s.aabb.min.z <= z && z <= s.aabb.max.z)
        .and_then(|s| colour_name(s.color))
}

/// Whether the locations cover at least three quarters of an elongated room's length.
fn goes_along(room: &Room, locations: &[Vec3]) -> bool {
    let r = &room.rect;
    let along_x = r.width() >= 2.0 * r.depth();
    if !along_x && r.depth() < 2.0 * r.width() {
        return false;
    }
    let coord = |p: &Vec3| if along_x { p.x } else { p.z };
    let lo = locations.iter().map(coord).fold(f32::INFINITY, f32::min);
    let hi = locations
        .iter()
        .map(coord)
        .fold(f32::NEG_INFINITY, f32::max);
    hi - lo >= 0.75 * r.width().max(r.depth())
}

/// The leg holding route location `i`.
pub(super) fn leg_of(legs: &[Leg], i: usize) -> usize {
    legs.iter()
        .position(|l| (l.first..=l.last).contains(&i))
        .unwrap_or(0)
}

/// The turn from the start heading onto the route.
pub(super) fn start_turn(path: &PathSample) -> Option<TurnFact> {
    let first = *path.reference.get(1)? - path.reference[0];
    let deg = heading_change_deg(path.start.forward(), first);
    Turn::from_deg(deg).map(|turn| TurnFact {
        turn,
        deg,
        index: 0,
        at_end: false,
        on_entering: false,
        halfway: false,
    })
}

/// Every turn of the reduced route, in the leg where it happens.
pub(super) fn add_turns(house: &House, legs: &mut [Leg], path: &PathSample) {
    let r = &path.reference;
    for i in 1..r.len().saturating_sub(1) {
        let deg = heading_change_deg(r[i] - r[i - 1], r[i + 1] - r[i]);
        let Some(turn) = Turn::from_deg(deg) else {
            continue;
        };
        let index = nearest_index(&path.locations, r[i]);
        let k = leg_of(legs, index);
        let leg = &mut legs[k];
        let rect = house.rooms.get(leg.room_id).map(|room| room.rect);
        let at_end = rect.is_some_and(|rect| near_short_end(&rect, r[i], END_M));
        let halfway = rect.is_some_and(|rect| halfway_along(&rect, r[i]));
        leg.events.push(Event::Turn(TurnFact {
            turn,
            deg,
            index,
            at_end,
            on_entering: k > 0 && index <= leg.first + ENTERING,
            halfway,
        }));
    }
}

/// Whether `p` is between a third and two thirds of the way along a room at least three
/// times as long as wide.
fn halfway_along(r: &sasra_scene::Rect, p: Vec3) -> bool {
    let (along, lo, len) = if r.width() >= 3.0 * r.depth() {
        (p.x, r.x0, r.width())
    } else if r.depth() >= 3.0 * r.width() {
        (p.z, r.z0, r.depth())
    } else {
        return false;
    };
    let t = (along - lo) / len;
    (0.35..=0.65).contains(&t)
}

/// The doorway each leg but the last leaves by.
pub(super) fn add_exits(scene: &Scene, legs: &mut [Leg], locs: &[Vec3]) {
    let house = scene.house;
    for k in 0..legs.len().saturating_sub(1) {
        let entry = (k > 0)
            .then(|| crossing_door(house, &legs[k - 1], &legs[k], locs))
            .flatten();
        legs[k].exit = exit(scene, &legs[k], &legs[k + 1], entry, locs);
    }
}

/// The index of the door joining two consecutive legs' rooms nearest where the route crosses.
fn crossing_door(house: &House, from: &Leg, to: &Leg, locs: &[Vec3]) -> Option<usize> {
    let p = locs[to.first];
    house
        .doors
        .iter()
        .enumerate()
        .filter(|(_, d)| {
            d.rooms.contains(&Some(from.room_id)) && d.rooms.contains(&Some(to.room_id))
        })
        .min_by(|a, b| a.1.center.distance(p).total_cmp(&b.1.center.distance(p)))
        .map(|(k, _)| k)
}

/// How the route leaves `leg` for `next`; `entry` is the doorway it came in by.
fn exit(scene: &Scene, leg: &Leg, next: &Leg, entry: Option<usize>, locs: &[Vec3]) -> Option<Exit> {
    let house = scene.house;
    let k = crossing_door(house, leg, next, locs)?;
    let door = &house.doors[k];
    let judge = next.first.saturating_sub(DOOR_LOOKBACK).max(leg.first);
    let side_from =
        |i: usize, d: &Door| travel_at(locs, i).and_then(|h| Side::of(locs[i], h, d.center));
    let side = side_from(judge, door);
    // The room's other doorways the route walks by before this one, by side.
    let others: Vec<&Door> = house
        .doors
        .iter()
        .enumerate()
        .filter(|(j, d)| *j != k && Some(*j) != entry && d.rooms.contains(&Some(leg.room_id)))
        .map(|(_, d)| d)
        .collect();
    let passed_side = |d: &Door| {
        let nearest = (leg.first..judge).min_by(|&a, &b| {
            locs[a]
                .distance(d.center)
                .total_cmp(&locs[b].distance(d.center))
        })?;
        let dist = locs[nearest].distance(d.center);
        (dist > 0.5 && dist < DOOR_PASSED_M)
            .then(|| side_from(nearest, d))
            .flatten()
    };
    let sides: Vec<Side> = others.iter().filter_map(|d| passed_side(d)).collect();
    let count = |s: Side| sides.iter().filter(|x| **x == s).count();
    let start = locs[leg.first];
    Some(Exit {
        side,
        ordinal: side
            .filter(|s| s.is_lateral())
            .map(|s| count(s) + 1)
            .filter(|n| *n <= 5),
        passed: [count(Side::Left), count(Side::Right)],
        at_end: house
            .rooms
            .get(leg.room_id)
            .is_some_and(|r| near_short_end(&r.rect, door.center, 0.4)),
        open_door: has_leaf(house, door),
        nearest: others
            .iter()
            .all(|d| d.center.distance(start) > door.center.distance(start)),
        only: others.is_empty() && entry.is_some(),
        across: entry.is_some_and(|e| across(house, leg.room_id, &house.doors[e], door)),
        next_to: next_to_door(scene, leg, door, locs, next.first),
        index: next.first,
    })
}

/// Whether doorways `a` and `b` are in opposite walls of the room.
fn across(house: &House, room: usize, a: &Door, b: &Door) -> bool {
    let Some(r) = house.rooms.get(room).map(|r| r.rect) else {
        return false;
    };
    let wall = |d: &Door| {
        let p = d.center;
        let gaps = [p.x - r.x0, r.x1 - p.x, p.z - r.z0, r.z1 - p.z];
        (0..4)
            .min_by(|&i, &j| gaps[i].total_cmp(&gaps[j]))
            .unwrap_or(0)
    };
    let (wa, wb) = (wall(a), wall(b));
    wa != wb && wa / 2 == wb / 2
}

/// A named thing standing on the floor within reach of the doorway, that the route passes
/// where it goes through the doorway (location `at`).
fn next_to_door(scene: &Scene, leg: &Leg, door: &Door, locs: &[Vec3], at: usize) -> Option<Look> {
    let from = locs[at];
    scene
        .named
        .iter()
        .filter(|(o, l)| o.room == leg.room_id && !l.on_wall && o.aabb.min.y < 0.05)
        .filter(|(o, _)| !only_as_part(o.class))
        .filter(|(o, _)| {
            floor_distance(&o.aabb, door.center) < 0.8
                && floor_distance(&o.aabb, from) < RELATED_M
                && passed_at(locs, &o.aabb, at, SAME_PLACE)
        })
        .min_by(|a, b| {
            floor_distance(&a.0.aabb, door.center)
                .total_cmp(&floor_distance(&b.0.aabb, door.center))
        })
        .map(|(_, l)| l.clone())
}

/// Whether an open door leaf hangs beside the doorway: a door-class object at least 0.5 m wide
/// and 1.5 m tall within reach of its centre.
fn has_leaf(house: &House, door: &Door) -> bool {
    house.objects.iter().any(|o| {
        let s = o.aabb.size();
        o.class == Class::DOOR
            && s.y > 1.5
            && s.x.max(s.z) > 0.5
            && floor_distance(&o.aabb, door.center) < 0.8
    })
}
