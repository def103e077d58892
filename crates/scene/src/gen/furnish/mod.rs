//! Furnishing: every room gets the objects its type calls for, against its walls or in its
//! middle, where they overlap nothing, keep the floor in front of each doorway clear, keep tall
//! things out of windows, cover at most a set share of the floor, and leave every doorway
//! reachable from every other.
//!
//! Candidate spots are tried in an order drawn from the room's own random stream (centred on a
//! wall for a bed, in a corner for a bathtub, near the middle for a dining table) and the first
//! that passes every check is taken, so placement never needs to undo anything.

mod frame;
mod models;
mod nav;
mod recipes;

use super::color::{pick, tone, WOODS};
use super::config::Spec;
use super::plan::{m, Plan, Side};
use super::structure::{skirting, window_board, SKIRT_CM};
use super::topology::{PlanDoor, PlanWindow};
use super::{stream, Builder};
use crate::{Aabb, Class, Object, Rect, Rng, RoomType};
pub(super) use frame::{Frame, Group, Item};

/// A doorway or window as one room sees it: the room's side it is on, its span along that
/// wall, and the heights it is open between.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Opening {
    side: Side,
    a0_m: f32,
    a1_m: f32,
    y0_m: f32,
    y1_m: f32,
}

/// Step between candidate spots along a wall.
const WALL_STEP_M: f32 = 0.05;
/// Step between candidate centres for free-standing groups.
const FREE_STEP_M: f32 = 0.1;
/// Kept between a group's far end and the wall it runs up to, so float rounding of `a + width`
/// can never reach into that wall.
const END_GAP_M: f32 = 0.001;
/// Parts lower than this (or than the doorways, if lower) must keep out of the floor in front of
/// doorways; lamps hung higher may pass over it.
const ZONE_TOP_M: f32 = 2.0;
/// Width of the trim around a doorway, and how far it stands off the wall.
const CASING_M: f32 = 0.07;
const CASING_DEPTH_M: f32 = 0.02;
/// Kept between a doorway's trim and its opening, so rounding never puts trim in the opening.
const CASING_GAP_M: f32 = 0.001;
/// A part this close to a wall counts as standing in front of that wall's windows.
const WINDOW_REACH_M: f32 = 0.3;
/// Walkability checks allowed per placement, which bounds the time a crowded room can take.
const NAV_CHECKS: usize = 24;

/// Where to look for a spot for a group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Spot {
    /// Back against any wall.
    Wall(Anchor),
    /// Back against the wall at this side.
    WallAt(Side, Anchor),
    /// Standing free, near the middle of the room first.
    Free,
    /// Centred in the room.
    Centre,
    /// Exactly here (a picture over the sofa just placed, a curtain beside a window).
    At(Frame),
}

/// Which spots along a wall come first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Anchor {
    Any,
    Centred,
    Corner,
}

/// What has been placed in a room: a solid, and whether it stands in an agent's way.
#[derive(Clone, Copy, Debug)]
struct Placed {
    aabb: Aabb,
    obstacle: bool,
}

/// A room being furnished: what is fixed about it and what has been placed so far.
#[derive(Debug)]
pub(super) struct RoomCtx {
    pub id: usize,
    pub room_type: RoomType,
    /// The floor furniture stands on: inside the walls, less the skirting boards.
    pub rect: Rect,
    /// The floor inside the walls, where door trim stands.
    walls: Rect,
    pub ceiling_m: f32,
    /// True when the house has a dining room, so the kitchen needs no table.
    pub house_has_dining: bool,
    windows: Vec<Opening>,
    /// The floor kept clear in front of each doorway.
    zones: Vec<Rect>,
    /// A point just inside each doorway, which the walkable floor must keep joined.
    seeds: Vec<(f32, f32)>,
    /// Parts starting below this height keep out of the `zones`.
    zone_top_m: f32,
    placed: Vec<Placed>,
    floor_used_m2: f32,
    floor_max_m2: f32,
}

/// Furnishes every room of the house into `b`; false when some room's essential piece (a
/// bedroom's bed, a bathroom's toilet, ...) found no spot. Every room is furnished either way.
pub(super) fn furnish(
    plan: &Plan,
    doors: &[PlanDoor],
    windows: &[PlanWindow],
    spec: &Spec,
    attempt_seed: u64,
    b: &mut Builder,
) -> bool {
    let mut rooms: Vec<RoomCtx> = (0..plan.rooms.len())
        .map(|r| RoomCtx::new(plan, r, doors, windows, spec))
        .collect();
    let mut rng = Rng::derive(attempt_seed, stream::DOOR_LEAVES);
    for d in doors {
        trim_doorway(&mut rooms, plan, d, spec, &mut rng, b);
        if spec.door_leaves {
            hang_door_leaf(&mut rooms, plan, d, spec, &mut rng, b);
        }
    }
    let mut complete = true;
    for room in &mut rooms {
        let mut rng = Rng::derive(attempt_seed, stream::FURNISH + room.id as u64);
        complete &= recipes::furnish_room(room, &mut rng, b);
    }
    complete
}

/// How room `r` sees door `d`, if the door is in one of its walls.
fn door_opening(plan: &Plan, r: usize, d: &PlanDoor, spec: &Spec) -> Option<Opening> {
    let side = Side::of(&plan.rooms[r].cl, d.along_x, d.line_cm)?;
    Some(Opening {
        side,
        a0_m: m(d.a0_cm),
        a1_m: m(d.a1_cm),
        y0_m: 0.0,
        y1_m: spec.door_height_m,
    })
}

/// Trim around a doorway on both sides of its wall: two jambs and a head, flat on the wall.
fn trim_doorway(
    rooms: &mut [RoomCtx],
    plan: &Plan,
    d: &PlanDoor,
    spec: &Spec,
    rng: &mut Rng,
    b: &mut Builder,
) {
    let color = tone(Class::DOOR, pick(&WOODS, rng), rng);
    let edge = CASING_M + CASING_GAP_M;
    for r in d.rooms {
        let Some(o) = door_opening(plan, r, d, spec) else {
            continue;
        };
        let w = o.a1_m - o.a0_m + 2.0 * edge;
        let (lintel, top) = (spec.door_height_m, spec.door_height_m + CASING_M);
        let casing = Item::decor(Class::DOOR)
            .with([0.0; 3], [CASING_M, top, CASING_DEPTH_M], color)
            .with([w - CASING_M, 0.0, 0.0], [w, top, CASING_DEPTH_M], color)
            .with(
                [CASING_M, lintel, 0.0],
                [w - CASING_M, top, CASING_DEPTH_M],
                color,
            );
        let frame = Frame::against(&rooms[r].walls, o.side, o.a0_m - edge, w);
        let group = Group::one(w, CASING_DEPTH_M, casing);
        rooms[r].place(&group, Spot::At(frame), rng, b);
    }
}

/// An open door leaf, flat on the wall beside its doorway (past its trim), in whichever of the two rooms and on
/// whichever side of the opening it first fits; none when it fits nowhere.
fn hang_door_leaf(
    rooms: &mut [RoomCtx],
    plan: &Plan,
    d: &PlanDoor,
    spec: &Spec,
    rng: &mut Rng,
    b: &mut Builder,
) {
    const GAP_M: f32 = CASING_M + 0.01;
    const THICKNESS_M: f32 = 0.035;
    let width = m(d.a1_cm - d.a0_cm) - 0.05;
    let height = spec.door_height_m - 0.05;
    let color = tone(Class::DOOR, pick(&WOODS, rng), rng);
    let leaf = Item::decor(Class::DOOR).with([0.0; 3], [width, height, THICKNESS_M], color);
    let group = Group::one(width, THICKNESS_M, leaf);
    let mut order = d.rooms;
    if rng.chance(0.5) {
        order.swap(0, 1);
    }
    let hinge_after = rng.chance(0.5);
    for r in order {
        let Some(o) = door_opening(plan, r, d, spec) else {
            continue;
        };
        let (after, before) = (o.a1_m + GAP_M, o.a0_m - GAP_M - width);
        let spots = if hinge_after {
            [after, before]
        } else {
            [before, after]
        };
        let ctx = &mut rooms[r];
        for a in spots {
            let frame = Frame::against(&ctx.rect, o.side, a, width);
            if ctx.place(&group, Spot::At(frame), rng, b).is_some() {
                return;
            }
        }
    }
}

impl RoomCtx {
    fn new(
        plan: &Plan,
        r: usize,
        doors: &[PlanDoor],
        windows: &[PlanWindow],
        spec: &Spec,
    ) -> RoomCtx {
        let room = &plan.rooms[r];
        let walls = room.interior(spec).to_rect();
        let rect = room.interior(spec).grown(-SKIRT_CM).to_rect();
        let door_openings: Vec<Opening> = doors
            .iter()
            .filter(|d| d.rooms.contains(&r))
            .filter_map(|d| door_opening(plan, r, d, spec))
            .collect();
        let fixed = windows
            .iter()
            .filter(|w| w.room == r)
            .map(|w| window_board(w, spec))
            .chain(skirting(plan, r, doors, spec))
            .map(|aabb| Placed {
                aabb,
                obstacle: false,
            })
            .collect();
        let windows = windows
            .iter()
            .filter(|w| w.room == r)
            .map(|w| Opening {
                side: w.side,
                a0_m: m(w.a0_cm),
                a1_m: m(w.a1_cm),
                y0_m: w.sill_m,
                y1_m: w.top_m,
            })
            .collect();
        let depth = spec.door_clearance_m;
        let seed_depth = (0.5f32).min(depth * 0.5);
        RoomCtx {
            id: r,
            room_type: room.room_type,
            rect,
            walls,
            ceiling_m: spec.ceiling_m,
            house_has_dining: plan
                .rooms
                .iter()
                .any(|p| p.room_type == RoomType::DiningRoom),
            windows,
            zones: door_openings
                .iter()
                .map(|o| band(&walls, o, depth))
                .collect(),
            seeds: door_openings
                .iter()
                .map(|o| inward(&rect, o, seed_depth))
                .collect(),
            zone_top_m: ZONE_TOP_M.min(spec.door_height_m),
            placed: fixed,
            floor_used_m2: 0.0,
            floor_max_m2: walls.area() * spec.max_floor_cover_fraction,
        }
    }

    /// The room's windows as (side, start, end along the wall, top), for hanging curtains.
    pub fn windows(&self) -> Vec<(Side, f32, f32, f32)> {
        self.windows
            .iter()
            .map(|w| (w.side, w.a0_m, w.a1_m, w.y1_m))
            .collect()
    }

    /// Places the first of `variants` that fits somewhere at `spot`; returns which one and
    /// where.
    pub fn place_first(
        &mut self,
        variants: &[Group],
        spot: Spot,
        rng: &mut Rng,
        b: &mut Builder,
    ) -> Option<(usize, Frame)> {
        variants
            .iter()
            .enumerate()
            .find_map(|(k, g)| self.place(g, spot, rng, b).map(|f| (k, f)))
    }

    /// Places `group` at the first candidate of `spot` that passes every check.
    pub fn place(
        &mut self,
        group: &Group,
        spot: Spot,
        rng: &mut Rng,
        b: &mut Builder,
    ) -> Option<Frame> {
        let mut nav_checks = NAV_CHECKS;
        for frame in self.candidates(group, spot, rng) {
            if let Some((items, floor_m2)) = self.check(group, &frame, &mut nav_checks) {
                self.commit(items, floor_m2, b);
                return Some(frame);
            }
            if nav_checks == 0 {
                break;
            }
        }
        None
    }

    fn candidates(&self, group: &Group, spot: Spot, rng: &mut Rng) -> Vec<Frame> {
        let (w, d) = (group.width_m, group.depth_m);
        match spot {
            Spot::Wall(anchor) => self.wall_frames(w, &Side::ALL, anchor, rng),
            Spot::WallAt(side, anchor) => self.wall_frames(w, &[side], anchor, rng),
            Spot::Free => self.free_frames(w, d, rng),
            Spot::Centre => {
                let (cx, cz) = self.rect.center();
                vec![Frame::centred(cx, cz, w, d, 0)]
            }
            Spot::At(frame) => vec![frame],
        }
    }

    /// The span along the wall at `side`.
    fn along(&self, side: Side) -> (f32, f32) {
        if side.along_x() {
            (self.rect.x0, self.rect.x1)
        } else {
            (self.rect.z0, self.rect.z1)
        }
    }

    fn wall_frames(&self, width: f32, sides: &[Side], anchor: Anchor, rng: &mut Rng) -> Vec<Frame> {
        let mut keyed = Vec::new();
        for &side in sides {
            let (lo, hi) = self.along(side);
            let last = hi - width - END_GAP_M;
            if last < lo {
                continue;
            }
            let mut spots = vec![lo, last];
            if anchor != Anchor::Corner {
                let steps = ((last - lo) / WALL_STEP_M).floor() as usize;
                spots.extend((1..=steps).map(|k| lo + k as f32 * WALL_STEP_M));
            }
            let mid = (lo + hi) * 0.5;
            for a in spots {
                let key = match anchor {
                    Anchor::Centred => (a + width * 0.5 - mid).abs() + 0.3 * rng.next_f32(),
                    Anchor::Any | Anchor::Corner => rng.next_f32(),
                };
                keyed.push((key, Frame::against(&self.rect, side, a, width)));
            }
        }
        sorted_frames(keyed)
    }

    /// Centres over the room on a grid, nearest the middle first, the group's width along the
    /// room's longer side first.
    fn free_frames(&self, w: f32, d: f32, rng: &mut Rng) -> Vec<Frame> {
        let r = &self.rect;
        let (cx, cz) = r.center();
        let long_x = r.width() >= r.depth();
        let mut keyed = Vec::new();
        for turns in [0u8, 1] {
            let (fx, fz) = if turns == 0 { (w, d) } else { (d, w) };
            let (x_lo, x_hi) = (r.x0 + fx * 0.5 + END_GAP_M, r.x1 - fx * 0.5 - END_GAP_M);
            let (z_lo, z_hi) = (r.z0 + fz * 0.5 + END_GAP_M, r.z1 - fz * 0.5 - END_GAP_M);
            if x_hi < x_lo || z_hi < z_lo {
                continue;
            }
            let across = if (turns == 0) == long_x { 0.0 } else { 0.5 };
            let nx = ((x_hi - x_lo) / FREE_STEP_M).floor() as usize;
            let nz = ((z_hi - z_lo) / FREE_STEP_M).floor() as usize;
            for j in 0..=nz {
                for i in 0..=nx {
                    let x = x_lo + i as f32 * FREE_STEP_M;
                    let z = z_lo + j as f32 * FREE_STEP_M;
                    let (dx, dz) = (x - cx, z - cz);
                    let off_centre = (dx * dx + dz * dz).sqrt();
                    let key = off_centre + across + 0.6 * rng.next_f32();
                    keyed.push((key, Frame::centred(x, z, w, d, turns)));
                }
            }
        }
        sorted_frames(keyed)
    }

    /// The group's items in room coordinates and the floor they cover, if `frame` passes
    /// every check; spends one of `nav_checks` when the walkability check runs.
    fn check(
        &self,
        group: &Group,
        frame: &Frame,
        nav_checks: &mut usize,
    ) -> Option<(Vec<Item>, f32)> {
        let items: Vec<Item> = group.items.iter().map(|it| it.framed(frame)).collect();
        if items
            .iter()
            .flat_map(|it| &it.parts)
            .any(|p| self.clashes(p))
        {
            return None;
        }
        let floor_m2: f32 = items
            .iter()
            .filter(|it| !it.decor && it.on_floor())
            .map(|it| footprint_m2(&it.bounds()))
            .sum();
        if self.floor_used_m2 + floor_m2 > self.floor_max_m2 {
            return None;
        }
        self.stays_walkable(&items, nav_checks)
            .then_some((items, floor_m2))
    }

    /// True when the part leaves the room, enters the floor kept clear before a doorway, stands
    /// in front of a window, or overlaps something already placed.
    fn clashes(&self, p: &frame::Part) -> bool {
        let aabb = p.aabb();
        !self.inside(p)
            || (p.lo.y < self.zone_top_m && self.zones.iter().any(|z| overlaps_2d(z, &aabb)))
            || self.blocks_window(p)
            || self.placed.iter().any(|q| q.aabb.overlaps(&aabb))
    }

    /// True when the room stays walkable with `items` added (trivially, when none of them is in
    /// an agent's way); false, without looking, once `nav_checks` is spent.
    fn stays_walkable(&self, items: &[Item], nav_checks: &mut usize) -> bool {
        let new: Vec<Aabb> = items
            .iter()
            .filter(|it| !it.decor)
            .flat_map(|it| it.parts.iter().filter(|p| in_body(p)).map(|p| p.aabb()))
            .collect();
        if new.is_empty() {
            return true;
        }
        if *nav_checks == 0 {
            return false;
        }
        *nav_checks -= 1;
        let old = self.placed.iter().filter(|p| p.obstacle).map(|p| &p.aabb);
        nav::walkable(&self.rect, old.chain(&new), &self.seeds)
    }

    fn commit(&mut self, items: Vec<Item>, floor_m2: f32, b: &mut Builder) {
        for item in items {
            let instance = b.instance();
            for p in &item.parts {
                b.solid(p.aabb(), p.class, instance, p.color);
                self.placed.push(Placed {
                    aabb: p.aabb(),
                    obstacle: !item.decor && in_body(p),
                });
            }
            b.objects.push(Object {
                instance,
                class: item.class,
                room: self.id,
                aabb: item.bounds(),
            });
        }
        self.floor_used_m2 += floor_m2;
    }

    /// True when the part lies within the room's walls and under its ceiling.
    fn inside(&self, p: &frame::Part) -> bool {
        let r = &self.walls;
        p.lo.x >= r.x0
            && p.hi.x <= r.x1
            && p.lo.z >= r.z0
            && p.hi.z <= r.z1
            && p.lo.y >= 0.0
            && p.hi.y <= self.ceiling_m
    }

    /// True when the part stands within reach of a wall, in front of a window in it and at its
    /// height: a wardrobe across the glass, a picture hung over it.
    fn blocks_window(&self, p: &frame::Part) -> bool {
        let r = &self.rect;
        self.windows.iter().any(|w| {
            let (gap, lo, hi) = match w.side {
                Side::MinZ => (p.lo.z - r.z0, p.lo.x, p.hi.x),
                Side::MaxZ => (r.z1 - p.hi.z, p.lo.x, p.hi.x),
                Side::MinX => (p.lo.x - r.x0, p.lo.z, p.hi.z),
                Side::MaxX => (r.x1 - p.hi.x, p.lo.z, p.hi.z),
            };
            gap <= WINDOW_REACH_M
                && lo < w.a1_m + 0.05
                && hi > w.a0_m - 0.05
                && p.hi.y > w.y0_m - 0.02
                && p.lo.y < w.y1_m
        })
    }
}

fn sorted_frames(mut keyed: Vec<(f32, Frame)>) -> Vec<Frame> {
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|(_, f)| f).collect()
}

/// True when the part is at a height where it blocks an agent's body.
fn in_body(p: &frame::Part) -> bool {
    p.lo.y < nav::BODY_Y_M.1 && p.hi.y > nav::BODY_Y_M.0
}

fn overlaps_2d(r: &Rect, b: &Aabb) -> bool {
    r.x0 < b.max.x && b.min.x < r.x1 && r.z0 < b.max.z && b.min.z < r.z1
}

fn footprint_m2(b: &Aabb) -> f32 {
    let s = b.size();
    s.x * s.z
}

/// The floor `depth` deep in front of an opening, inside the room.
fn band(rect: &Rect, o: &Opening, depth: f32) -> Rect {
    let (a0, a1) = (o.a0_m, o.a1_m);
    match o.side {
        Side::MinZ => Rect {
            x0: a0,
            z0: rect.z0,
            x1: a1,
            z1: (rect.z0 + depth).min(rect.z1),
        },
        Side::MaxZ => Rect {
            x0: a0,
            z0: (rect.z1 - depth).max(rect.z0),
            x1: a1,
            z1: rect.z1,
        },
        Side::MinX => Rect {
            x0: rect.x0,
            z0: a0,
            x1: (rect.x0 + depth).min(rect.x1),
            z1: a1,
        },
        Side::MaxX => Rect {
            x0: (rect.x1 - depth).max(rect.x0),
            z0: a0,
            x1: rect.x1,
            z1: a1,
        },
    }
}

/// The point `depth` into the room from the middle of an opening.
fn inward(rect: &Rect, o: &Opening, depth: f32) -> (f32, f32) {
    let mid = (o.a0_m + o.a1_m) * 0.5;
    match o.side {
        Side::MinZ => (mid, rect.z0 + depth),
        Side::MaxZ => (mid, rect.z1 - depth),
        Side::MinX => (rect.x0 + depth, mid),
        Side::MaxX => (rect.x1 - depth, mid),
    }
}
