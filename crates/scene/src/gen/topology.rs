//! Which rooms touch, where doorways join them, and where windows pierce the outer walls.
//!
//! Doorways follow a minimum spanning tree of the rooms' adjacency graph (so every room is
//! reachable from every other), weighted so that hallways and living rooms become the hubs and
//! bathrooms open off them rather than off the kitchen; a few extra doors between public rooms
//! add loops, as real homes have.

use super::config::Spec;
use super::plan::{range10, IRect, Plan, Side};
use crate::{Rng, RoomType};

/// A run of wall line that two rooms share.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct SharedWall {
    pub rooms: [usize; 2],
    /// True when the wall runs along x (it lies at z = `line_cm`).
    pub along_x: bool,
    pub line_cm: i32,
    /// The shared span along the line, between the centre lines of the walls at its ends.
    pub s0_cm: i32,
    pub s1_cm: i32,
}

impl SharedWall {
    /// True when a doorway fits with its margins: the walls at the span's ends take half a wall
    /// thickness each.
    pub fn fits_door(&self, spec: &Spec) -> bool {
        self.s1_cm - self.s0_cm - spec.wall_cm >= spec.door_cm + 2 * spec.door_margin_cm
    }
}

/// The wall rooms `i` (at `a`) and `j` (at `b`) share, if they touch along more than a point.
pub(super) fn shared_wall(i: usize, a: &IRect, j: usize, b: &IRect) -> Option<SharedWall> {
    let wall = |along_x, line_cm, s0_cm: i32, s1_cm: i32| {
        (s1_cm > s0_cm).then_some(SharedWall {
            rooms: [i, j],
            along_x,
            line_cm,
            s0_cm,
            s1_cm,
        })
    };
    let (x_lo, x_hi) = (a.x0.max(b.x0), a.x1.min(b.x1));
    let (z_lo, z_hi) = (a.z0.max(b.z0), a.z1.min(b.z1));
    if a.x1 == b.x0 || a.x0 == b.x1 {
        let line = if a.x1 == b.x0 { a.x1 } else { a.x0 };
        wall(false, line, z_lo, z_hi)
    } else if a.z1 == b.z0 || a.z0 == b.z1 {
        let line = if a.z1 == b.z0 { a.z1 } else { a.z0 };
        wall(true, line, x_lo, x_hi)
    } else {
        None
    }
}

/// Every shared wall of the plan, in room-pair order.
pub(super) fn shared_walls(plan: &Plan) -> Vec<SharedWall> {
    let rooms = &plan.rooms;
    (0..rooms.len())
        .flat_map(|i| (i + 1..rooms.len()).map(move |j| (i, j)))
        .filter_map(|(i, j)| shared_wall(i, &rooms[i].cl, j, &rooms[j].cl))
        .collect()
}

/// A doorway of a plan: the rooms it joins and its opening along their shared wall line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct PlanDoor {
    pub rooms: [usize; 2],
    pub along_x: bool,
    pub line_cm: i32,
    pub a0_cm: i32,
    pub a1_cm: i32,
}

/// Where an opening is cut through a wall: the wall's line, which way it runs, its span.
pub(super) fn opening_rect(along_x: bool, line: i32, a0: i32, a1: i32, spec: &Spec) -> IRect {
    let h = spec.half_wall_cm;
    if along_x {
        IRect {
            x0: a0,
            z0: line - h,
            x1: a1,
            z1: line + h,
        }
    } else {
        IRect {
            x0: line - h,
            z0: a0,
            x1: line + h,
            z1: a1,
        }
    }
}

impl PlanDoor {
    /// The gap the doorway cuts through the wall.
    pub fn opening(&self, spec: &Spec) -> IRect {
        opening_rect(self.along_x, self.line_cm, self.a0_cm, self.a1_cm, spec)
    }
}

/// How much a doorway between two room types is disliked; the spanning tree takes the cheapest.
fn pair_cost(a: RoomType, b: RoomType) -> f64 {
    use RoomType::*;
    let both = |s: RoomType, t: RoomType| (a == s && b == t) || (a == t && b == s);
    let hub = a == Hallway || b == Hallway;
    let public =
        both(LivingRoom, Kitchen) || both(LivingRoom, DiningRoom) || both(Kitchen, DiningRoom);
    if hub || public {
        1.0
    } else if both(Kitchen, Laundry) {
        1.5
    } else if both(LivingRoom, Bedroom) || both(LivingRoom, Office) || both(Bedroom, Bathroom) {
        2.0
    } else if both(LivingRoom, Bathroom) || both(DiningRoom, Office) || both(LivingRoom, Laundry) {
        2.5
    } else {
        5.0
    }
}

/// Extra doors are only added between rooms this cheap to join (public rooms, hallway).
const EXTRA_DOOR_MAX_COST: f64 = 1.5;

/// The plan's doorways: a spanning tree of door-wide shared walls plus up to
/// `spec.extra_doors` more; `None` when some room cannot be reached, or when `one_bath_door`
/// and some room can only be reached through a bathroom (bathrooms get one door, as in almost
/// every real home).
pub(super) fn choose_doors(
    plan: &Plan,
    walls: &[SharedWall],
    spec: &Spec,
    one_bath_door: bool,
    rng: &mut Rng,
) -> Option<Vec<PlanDoor>> {
    let mut candidates: Vec<(f64, f64, usize)> = walls
        .iter()
        .enumerate()
        .filter(|(_, w)| w.fits_door(spec))
        .map(|(k, w)| {
            let [a, b] = w.rooms.map(|r| plan.rooms[r].room_type);
            let cost = pair_cost(a, b);
            (cost + 0.5 * f64::from(rng.next_f32()), cost, k)
        })
        .collect();
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.cmp(&y.2)));
    let mut sets = DisjointSets::new(plan.rooms.len());
    let mut chosen = Vec::new();
    let mut spare = Vec::new();
    let is_bath = |r: usize| plan.rooms[r].room_type == RoomType::Bathroom;
    for &(_, cost, k) in &candidates {
        let [a, b] = walls[k].rooms;
        if sets.union(a, b) {
            chosen.push(k);
        } else if cost <= EXTRA_DOOR_MAX_COST && !is_bath(a) && !is_bath(b) {
            spare.push(k);
        }
    }
    let doors_of = |r: usize| {
        chosen
            .iter()
            .filter(|&&k| walls[k].rooms.contains(&r))
            .count()
    };
    let bath_hub = one_bath_door && (0..plan.rooms.len()).any(|r| is_bath(r) && doors_of(r) > 1);
    if sets.count() != 1 || bath_hub {
        return None;
    }
    chosen.extend(
        spare
            .into_iter()
            .filter(|_| rng.chance(0.5))
            .take(spec.extra_doors),
    );
    chosen.sort_unstable();
    Some(
        chosen
            .iter()
            .map(|&k| place_door(&walls[k], spec, rng))
            .collect(),
    )
}

/// A doorway somewhere along a shared wall that fits it: a third of the time hard by either
/// end (as most real doors are), otherwise anywhere.
fn place_door(w: &SharedWall, spec: &Spec, rng: &mut Rng) -> PlanDoor {
    let keep = spec.half_wall_cm + spec.door_margin_cm;
    let (lo, hi) = (w.s0_cm + keep, w.s1_cm - keep - spec.door_cm);
    let a0 = match rng.range_usize(0, 3) {
        0 => lo,
        1 => hi,
        _ => lo + rng.range_usize(0, (hi - lo).max(0) as usize + 1) as i32,
    };
    PlanDoor {
        rooms: w.rooms,
        along_x: w.along_x,
        line_cm: w.line_cm,
        a0_cm: a0,
        a1_cm: a0 + spec.door_cm,
    }
}

/// Union-find over room ids, to grow the spanning tree.
#[derive(Debug)]
struct DisjointSets {
    parent: Vec<usize>,
    sets: usize,
}

impl DisjointSets {
    fn new(n: usize) -> DisjointSets {
        DisjointSets {
            parent: (0..n).collect(),
            sets: n,
        }
    }

    fn root(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Joins the sets of `a` and `b`; false when they were already one.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.root(a), self.root(b));
        if ra == rb {
            return false;
        }
        self.parent[ra.max(rb)] = ra.min(rb);
        self.sets -= 1;
        true
    }

    fn count(&self) -> usize {
        self.sets
    }
}

/// A window of a plan: its room, the room's side it pierces, its span along that wall line and
/// its sill and top heights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PlanWindow {
    pub room: usize,
    pub side: Side,
    pub line_cm: i32,
    pub a0_cm: i32,
    pub a1_cm: i32,
    pub sill_m: f32,
    pub top_m: f32,
}

impl PlanWindow {
    pub fn opening(&self, spec: &Spec) -> IRect {
        opening_rect(
            self.side.along_x(),
            self.line_cm,
            self.a0_cm,
            self.a1_cm,
            spec,
        )
    }
}

/// How many windows a room of a type gets, how wide (cm) and how high their sills are (m).
struct WindowSpec {
    count: (usize, usize),
    width_cm: (i32, i32),
    sill_m: f32,
}

fn window_spec(t: RoomType, spec: &Spec) -> WindowSpec {
    let sill = spec.window_sill_m;
    let (count, width_cm, sill_m) = match t {
        RoomType::LivingRoom => ((1, 3), (120, 200), sill),
        RoomType::Bedroom | RoomType::DiningRoom => ((1, 2), (100, 160), sill),
        RoomType::Office => ((1, 1), (100, 140), sill),
        // Over the counters, whose taps and microwaves reach 1.2 m.
        RoomType::Kitchen => ((1, 1), (90, 140), sill.max(1.25)),
        RoomType::Bathroom => ((0, 1), (50, 70), sill.max(1.4)),
        RoomType::Laundry => ((0, 1), (60, 90), sill.max(1.2)),
        RoomType::Hallway => ((0, 1), (60, 90), sill),
    };
    WindowSpec {
        count,
        width_cm,
        sill_m: sill_m.min(spec.window_top_m - 0.3),
    }
}

/// Least wall kept between a window and the corner of its wall.
const WINDOW_MARGIN_CM: i32 = 40;

/// Windows in the outer walls, by room type, at most one per stretch of outer wall.
pub(super) fn choose_windows(
    plan: &Plan,
    walls: &[SharedWall],
    spec: &Spec,
    rng: &mut Rng,
) -> Vec<PlanWindow> {
    let mut windows = Vec::new();
    for (room, r) in plan.rooms.iter().enumerate() {
        let ws = window_spec(r.room_type, spec);
        let count = rng.range_usize(ws.count.0, ws.count.1 + 1);
        let mut spans = outer_spans(plan, walls, room);
        rng.shuffle(&mut spans);
        let keep = spec.half_wall_cm + WINDOW_MARGIN_CM;
        for (side, line_cm, s0, s1) in spans {
            if windows
                .iter()
                .filter(|w: &&PlanWindow| w.room == room)
                .count()
                >= count
            {
                break;
            }
            let width = range10(rng, ws.width_cm.0, ws.width_cm.1).min(s1 - s0 - 2 * keep);
            if width < ws.width_cm.0 {
                continue;
            }
            let (lo, hi) = (s0 + keep, s1 - keep - width);
            let mid = (lo + hi) / 2;
            let a0 = range10(rng, (lo + mid) / 2, (mid + hi) / 2);
            windows.push(PlanWindow {
                room,
                side,
                line_cm,
                a0_cm: a0,
                a1_cm: a0 + width,
                sill_m: ws.sill_m,
                top_m: spec.window_top_m,
            });
        }
    }
    windows
}

/// The stretches of a room's walls that face outside: each side's span less the spans it
/// shares with neighbours, as (side, line, start, end).
fn outer_spans(plan: &Plan, walls: &[SharedWall], room: usize) -> Vec<(Side, i32, i32, i32)> {
    let cl = plan.rooms[room].cl;
    let mut spans = Vec::new();
    for side in Side::ALL {
        let (line, a, b) = side.extent(&cl);
        let mut shared: Vec<(i32, i32)> = walls
            .iter()
            .filter(|w| w.rooms.contains(&room) && w.along_x == side.along_x() && w.line_cm == line)
            .map(|w| (w.s0_cm, w.s1_cm))
            .collect();
        shared.sort_unstable();
        let mut start = a;
        for (s0, s1) in shared.into_iter().chain([(b, b)]) {
            if s0 > start {
                spans.push((side, line, start, s0));
            }
            start = start.max(s1);
        }
    }
    spans
}
