//! Floor plans: each room a rectangle on the walls' centre lines, in whole centimetres.
//!
//! Two neighbours share a line exactly; the wall between them is the band of wall thickness
//! around that line, and a room's floor inside its walls is its rectangle shrunk by half a wall.
//! Small houses slice one rectangle among their rooms (a slicing floor plan, as in Marson and
//! Musse, 2010, "Automatic Real-Time Generation of Floor Plans Based on Squarified Treemaps");
//! houses with a hallway line their private rooms up along both sides of it and slice the public
//! rooms into a block at its end.

use super::config::Spec;
use super::rooms::{is_public, target_area_m2, target_width_m};
use super::topology::shared_wall;
use crate::{Rect, Rng, RoomType};

/// An axis-aligned rectangle in whole centimetres.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct IRect {
    pub x0: i32,
    pub z0: i32,
    pub x1: i32,
    pub z1: i32,
}

impl IRect {
    pub fn w(&self) -> i32 {
        self.x1 - self.x0
    }

    pub fn d(&self) -> i32 {
        self.z1 - self.z0
    }

    /// This rectangle with every side moved out by `by` (in, for a negative `by`).
    pub fn grown(&self, by: i32) -> IRect {
        IRect {
            x0: self.x0 - by,
            z0: self.z0 - by,
            x1: self.x1 + by,
            z1: self.z1 + by,
        }
    }

    /// True when the point `(x2 / 2, z2 / 2)` lies strictly inside. Points come doubled so that
    /// the centre of a cell between two whole centimetres is still an integer.
    pub fn holds2(&self, x2: i64, z2: i64) -> bool {
        2 * i64::from(self.x0) < x2
            && x2 < 2 * i64::from(self.x1)
            && 2 * i64::from(self.z0) < z2
            && z2 < 2 * i64::from(self.z1)
    }

    /// The same rectangle in metres.
    pub fn to_rect(self) -> Rect {
        Rect {
            x0: m(self.x0),
            z0: m(self.z0),
            x1: m(self.x1),
            z1: m(self.z1),
        }
    }

    fn transposed(&self) -> IRect {
        IRect {
            x0: self.z0,
            z0: self.x0,
            x1: self.z1,
            z1: self.x1,
        }
    }

    fn mirrored(&self, x: bool, z: bool) -> IRect {
        let mut r = *self;
        if x {
            (r.x0, r.x1) = (-self.x1, -self.x0);
        }
        if z {
            (r.z0, r.z1) = (-self.z1, -self.z0);
        }
        r
    }

    fn shifted(&self, dx: i32, dz: i32) -> IRect {
        IRect {
            x0: self.x0 + dx,
            z0: self.z0 + dz,
            x1: self.x1 + dx,
            z1: self.z1 + dz,
        }
    }
}

/// Centimetres to metres; every plan coordinate goes through here, so equal centimetres give
/// equal `f32`s.
pub(super) fn m(cm: i32) -> f32 {
    cm as f32 / 100.0
}

/// One side of a room: its wall at the room's least or greatest x or z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    MinX,
    MaxX,
    MinZ,
    MaxZ,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::MinZ, Side::MaxX, Side::MaxZ, Side::MinX];

    /// True when the wall on this side runs along x (it lies at a fixed z).
    pub fn along_x(self) -> bool {
        matches!(self, Side::MinZ | Side::MaxZ)
    }

    pub fn opposite(self) -> Side {
        match self {
            Side::MinX => Side::MaxX,
            Side::MaxX => Side::MinX,
            Side::MinZ => Side::MaxZ,
            Side::MaxZ => Side::MinZ,
        }
    }

    /// The side of `r` lying on the wall line at `line` (a z when `along_x`, else an x).
    pub fn of(r: &IRect, along_x: bool, line: i32) -> Option<Side> {
        match (along_x, line) {
            (true, l) if l == r.z0 => Some(Side::MinZ),
            (true, l) if l == r.z1 => Some(Side::MaxZ),
            (false, l) if l == r.x0 => Some(Side::MinX),
            (false, l) if l == r.x1 => Some(Side::MaxX),
            _ => None,
        }
    }

    /// This side of `r`: the line its wall lies on and the span it covers along that line.
    pub fn extent(self, r: &IRect) -> (i32, i32, i32) {
        match self {
            Side::MinZ => (r.z0, r.x0, r.x1),
            Side::MaxZ => (r.z1, r.x0, r.x1),
            Side::MinX => (r.x0, r.z0, r.z1),
            Side::MaxX => (r.x1, r.z0, r.z1),
        }
    }
}

/// A room of a plan: its type and its rectangle on the walls' centre lines.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct PlanRoom {
    pub room_type: RoomType,
    pub cl: IRect,
}

impl PlanRoom {
    /// The floor inside the walls.
    pub fn interior(&self, spec: &Spec) -> IRect {
        self.cl.grown(-spec.half_wall_cm)
    }
}

/// Rooms whose rectangles tile part of the plane without overlapping; a room's id is its index.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Plan {
    pub rooms: Vec<PlanRoom>,
}

/// A random plan for these room types, turned and mirrored at random; `None` when this draw
/// cannot fit them within the size limits.
pub(super) fn random_plan(types: &[RoomType], spec: &Spec, rng: &mut Rng) -> Option<Plan> {
    let plan = if types.contains(&RoomType::Hallway) {
        spine_plan(types, spec, rng)?
    } else {
        sliced_plan(types, spec, rng)?
    };
    let plan = oriented(plan, rng);
    plan.rooms
        .iter()
        .all(|r| size_miss(r.room_type, &r.cl, spec) == 0)
        .then_some(plan)
}

/// The fallback plan: rooms of middling size in a row along x, each sharing a full wall with the
/// next, so it always fits the limits and every pair of neighbours can take a door.
pub(super) fn row_plan(types: &[RoomType], spec: &Spec) -> Plan {
    let side = (spec.min_side_cm + spec.max_side_cm) / 2 + spec.wall_cm;
    let mut x = 0;
    let rooms = types
        .iter()
        .map(|&room_type| {
            let w = if room_type == RoomType::Hallway {
                spec.min_hall_cm + spec.wall_cm
            } else {
                side
            };
            let cl = IRect {
                x0: x,
                z0: 0,
                x1: x + w,
                z1: side,
            };
            x += w;
            PlanRoom { room_type, cl }
        })
        .collect();
    Plan { rooms }
}

/// How far (cm) the sides of a room inside its walls fall outside their limits; 0 when they
/// fit. A hallway's short side has the hallway limits and its long side no upper limit.
fn size_miss(t: RoomType, cl: &IRect, spec: &Spec) -> i32 {
    let (w, d) = (cl.w() - spec.wall_cm, cl.d() - spec.wall_cm);
    let (short, long) = (w.min(d), w.max(d));
    let outside = |v: i32, lo: i32, hi: i32| (lo - v).max(0) + (v - hi).max(0);
    if t == RoomType::Hallway {
        outside(short, spec.min_hall_cm, spec.max_hall_cm) + outside(long, short, i32::MAX)
    } else {
        let (lo, hi) = (spec.min_side_cm, spec.max_side_cm);
        outside(short, lo, hi) + outside(long, lo, hi)
    }
}

/// A random length in `lo..=hi` on a 10 cm grid counted from `lo`; `lo` for an empty range.
pub(super) fn range10(rng: &mut Rng, lo: i32, hi: i32) -> i32 {
    let steps = ((hi - lo) / 10).max(0) as usize;
    lo + 10 * rng.range_usize(0, steps + 1) as i32
}

fn round10(v: f64) -> i32 {
    (v / 10.0).round() as i32 * 10
}

/// Turns the plan a quarter turn and mirrors it, each at random, so layouts face every way, then
/// moves its least corner to the origin.
fn oriented(mut plan: Plan, rng: &mut Rng) -> Plan {
    let (transpose, flip_x, flip_z) = (rng.chance(0.5), rng.chance(0.5), rng.chance(0.5));
    for r in &mut plan.rooms {
        let cl = if transpose { r.cl.transposed() } else { r.cl };
        r.cl = cl.mirrored(flip_x, flip_z);
    }
    let x_min = plan.rooms.iter().map(|r| r.cl.x0).min().unwrap_or(0);
    let z_min = plan.rooms.iter().map(|r| r.cl.z0).min().unwrap_or(0);
    for r in &mut plan.rooms {
        r.cl = r.cl.shifted(-x_min, -z_min);
    }
    plan
}

/// A room waiting for its rectangle in a slicing layout, with the centre-line area it aims for.
#[derive(Clone, Copy, Debug)]
struct Leaf {
    room_type: RoomType,
    area_cm2: f64,
}

fn leaves(types: &[RoomType], spec: &Spec, rng: &mut Rng) -> Vec<Leaf> {
    types
        .iter()
        .map(|&room_type| {
            let side_cm =
                f64::from(target_area_m2(room_type, rng)).sqrt() * 100.0 + f64::from(spec.wall_cm);
            Leaf {
                room_type,
                area_cm2: side_cm * side_cm,
            }
        })
        .collect()
}

/// Score of a slicing above which some room broke its size limits.
const INFEASIBLE: f64 = 1.0e3;
/// Slicings of up to this many rooms try every split; larger ones split the list in half.
const EXHAUSTIVE_LEAVES: usize = 6;
/// Outline shapes drawn for one slicing before the attempt gives up.
const SHAPE_TRIES: usize = 12;

/// One rectangle sliced among all the rooms: public rooms at one end, bathrooms at the other
/// (where they are more often leaves of the door tree than a passage between bedrooms), the
/// order within each group and the outline's shape redrawn on each of a few tries.
fn sliced_plan(types: &[RoomType], spec: &Spec, rng: &mut Rng) -> Option<Plan> {
    let zone = |t: &RoomType| match t {
        t if is_public(*t) => 0,
        RoomType::Bathroom => 2,
        _ => 1,
    };
    let all = leaves(types, spec, rng);
    let total: f64 = all.iter().map(|l| l.area_cm2).sum();
    (0..SHAPE_TRIES).find_map(|_| {
        let mut order = all.clone();
        rng.shuffle(&mut order);
        order.sort_by_key(|l| zone(&l.room_type));
        let aspect = f64::from(rng.range_f32(1.0, 2.0));
        let w = round10((total * aspect).sqrt()).max(10);
        let d = round10(total / f64::from(w)).max(10);
        let (score, rects) = slice(
            IRect {
                x0: 0,
                z0: 0,
                x1: w,
                z1: d,
            },
            &order,
            spec,
        );
        (score < INFEASIBLE).then(|| zip_rooms(&order, rects))
    })
}

fn zip_rooms(leaves: &[Leaf], rects: Vec<IRect>) -> Plan {
    let rooms = leaves
        .iter()
        .zip(rects)
        .map(|(l, cl)| PlanRoom {
            room_type: l.room_type,
            cl,
        })
        .collect();
    Plan { rooms }
}

/// The best guillotine slicing of `rect` among `leaves`, kept in order: the lowest total shape
/// penalty over the split points and both cut directions, and the rectangles it gives.
fn slice(rect: IRect, leaves: &[Leaf], spec: &Spec) -> (f64, Vec<IRect>) {
    match leaves {
        [] => (0.0, Vec::new()),
        [leaf] => (leaf_penalty(&rect, leaf, spec), vec![rect]),
        _ => best_cut(rect, leaves, spec),
    }
}

fn best_cut(rect: IRect, leaves: &[Leaf], spec: &Spec) -> (f64, Vec<IRect>) {
    let total: f64 = leaves.iter().map(|l| l.area_cm2).sum();
    let splits: Vec<usize> = if leaves.len() <= EXHAUSTIVE_LEAVES {
        (1..leaves.len()).collect()
    } else {
        vec![leaves.len() / 2]
    };
    let mut best = (f64::INFINITY, Vec::new());
    for k in splits {
        let frac = leaves[..k].iter().map(|l| l.area_cm2).sum::<f64>() / total;
        let singles = (k == 1, leaves.len() - k == 1);
        for at_x in [true, false] {
            for c in cut_points(&rect, at_x, frac, singles, spec) {
                let (a, b) = cut_at(&rect, at_x, c);
                let (score_a, rects_a) = slice(a, &leaves[..k], spec);
                if score_a >= best.0 {
                    continue;
                }
                let (score_b, rects_b) = slice(b, &leaves[k..], spec);
                if score_a + score_b < best.0 {
                    best = (score_a + score_b, [rects_a, rects_b].concat());
                }
            }
        }
    }
    best
}

/// Where to try cutting `rect` (at an x when `at_x`, else at a z) so the first part holds
/// `frac` of it, on a 10 cm grid: the proportional cut, and, where a part is a single room
/// (`singles`), the nearest cut that keeps that room's side within the size limits, since a
/// small room's share of a long strip is often too thin to be a room.
fn cut_points(rect: &IRect, at_x: bool, frac: f64, singles: (bool, bool), spec: &Spec) -> Vec<i32> {
    let (lo, hi) = if at_x {
        (rect.x0, rect.x1)
    } else {
        (rect.z0, rect.z1)
    };
    let c = lo + round10(f64::from(hi - lo) * frac);
    let (min, max) = (
        spec.min_side_cm + spec.wall_cm,
        spec.max_side_cm + spec.wall_cm,
    );
    let mut snapped = c;
    if singles.0 {
        snapped = snapped.clamp(lo + min, (lo + max).max(lo + min));
    }
    if singles.1 {
        snapped = snapped.clamp((hi - max).min(hi - min), hi - min);
    }
    let mut points = vec![c];
    if snapped != c {
        points.push(snapped);
    }
    points.retain(|p| lo < *p && *p < hi);
    points
}

fn cut_at(rect: &IRect, at_x: bool, c: i32) -> (IRect, IRect) {
    if at_x {
        (IRect { x1: c, ..*rect }, IRect { x0: c, ..*rect })
    } else {
        (IRect { z1: c, ..*rect }, IRect { z0: c, ..*rect })
    }
}

/// How badly a rectangle suits a room: past `INFEASIBLE` when it breaks the size limits, else
/// how far from square it is plus how far its area is from the room's aim.
fn leaf_penalty(cl: &IRect, leaf: &Leaf, spec: &Spec) -> f64 {
    let miss = size_miss(leaf.room_type, cl, spec);
    if miss > 0 {
        return INFEASIBLE + f64::from(miss);
    }
    let (w, d) = (f64::from(cl.w()), f64::from(cl.d()));
    let aspect = w.max(d) / w.min(d);
    let area_err = w * d / leaf.area_cm2 - 1.0;
    // Plain products rather than `powi`, whose rounding is not pinned down across platforms.
    (aspect - 1.0) * (aspect - 1.0) + 0.5 * area_err * area_err
}

/// A hallway along x with a row of private rooms either side, and the public rooms sliced into
/// a block at its low-x end that the hallway opens into.
fn spine_plan(types: &[RoomType], spec: &Spec, rng: &mut Rng) -> Option<Plan> {
    let (mut rooms, hallway) = hallway_with_rows(types, spec, rng)?;
    rooms.extend(public_block(types, &hallway, spec, rng)?);
    Some(Plan { rooms })
}

/// The private rooms in a row either side of a hallway running along x from x = 0; returns
/// them with the hallway's rectangle.
fn hallway_with_rows(
    types: &[RoomType],
    spec: &Spec,
    rng: &mut Rng,
) -> Option<(Vec<PlanRoom>, IRect)> {
    let [top, bottom] = private_rows(types, spec, rng)?;
    let wall = spec.wall_cm;
    let (lo, hi) = (spec.min_side_cm + wall, spec.max_side_cm + wall);
    let row_depth =
        |rng: &mut Rng| range10(rng, spec.min_side_cm, spec.max_side_cm.min(450)) + wall;
    let (d_bottom, d_top) = (row_depth(rng), row_depth(rng));
    let hall = range10(rng, spec.min_hall_cm, spec.max_hall_cm) + wall;
    let (top, want_top): (Vec<RoomType>, Vec<i32>) = top.into_iter().unzip();
    let (bottom, want_bottom): (Vec<RoomType>, Vec<i32>) = bottom.into_iter().unzip();
    let length = row_length(&want_top, &want_bottom, lo, hi, rng)?;
    let hallway = IRect {
        x0: 0,
        z0: d_bottom,
        x1: length,
        z1: d_bottom + hall,
    };
    let mut rooms = Vec::new();
    let widths = partition(length, &want_bottom, lo, hi)?;
    push_row(&mut rooms, &bottom, &widths, 0, hallway.z0);
    rooms.push(PlanRoom {
        room_type: RoomType::Hallway,
        cl: hallway,
    });
    let widths = partition(length, &want_top, lo, hi)?;
    push_row(&mut rooms, &top, &widths, hallway.z1, hallway.z1 + d_top);
    Some((rooms, hallway))
}

/// The private rooms with the widths they want along the hallway, split into two rows that
/// want about the same length, each in random order; `None` with fewer than two.
fn private_rows(
    types: &[RoomType],
    spec: &Spec,
    rng: &mut Rng,
) -> Option<[Vec<(RoomType, i32)>; 2]> {
    let wanted: Vec<(RoomType, i32)> = types
        .iter()
        .filter(|t| !is_public(**t) && **t != RoomType::Hallway)
        .map(|&t| {
            let width = round10(f64::from(target_width_m(t, rng)) * 100.0);
            (t, width + spec.wall_cm)
        })
        .collect();
    if wanted.len() < 2 {
        return None;
    }
    let mut rows = balanced_rows(wanted);
    for row in &mut rows {
        rng.shuffle(row);
    }
    Some(rows)
}

/// Rooms split between the hallway's two sides so both sides want about the same length:
/// widest first, each to the side wanting less so far (ties to the first side).
fn balanced_rows(mut wanted: Vec<(RoomType, i32)>) -> [Vec<(RoomType, i32)>; 2] {
    wanted.sort_by_key(|(_, w)| std::cmp::Reverse(*w));
    let mut rows = [Vec::new(), Vec::new()];
    let mut sums = [0, 0];
    for room in wanted {
        let side = usize::from(sums[1] < sums[0]);
        sums[side] += room.1;
        rows[side].push(room);
    }
    rows
}

/// The hallway's length: about what its rooms want, within what both rows can fill.
fn row_length(top: &[i32], bottom: &[i32], lo: i32, hi: i32, rng: &mut Rng) -> Option<i32> {
    let (n_top, n_bottom) = (top.len() as i32, bottom.len() as i32);
    let (shortest, longest) = (n_top.max(n_bottom) * lo, n_top.min(n_bottom) * hi);
    if shortest > longest {
        return None;
    }
    let want = top.iter().sum::<i32>().max(bottom.iter().sum());
    let want = round10(f64::from(want) * f64::from(rng.range_f32(0.95, 1.1)));
    Some(want.clamp(shortest, longest))
}

/// Splits `total` into one width per entry of `want`, each within `lo..=hi`, near `want`'s
/// proportions; `None` when no split fits.
fn partition(total: i32, want: &[i32], lo: i32, hi: i32) -> Option<Vec<i32>> {
    let n = want.len() as i32;
    let sum: i32 = want.iter().sum();
    if n == 0 || sum <= 0 || n * lo > total || n * hi < total {
        return None;
    }
    let mut widths: Vec<i32> = want
        .iter()
        .map(|w| round10(f64::from(total) * f64::from(*w) / f64::from(sum)).clamp(lo, hi))
        .collect();
    let mut residual = total - widths.iter().sum::<i32>();
    let (mut i, mut stalled) = (0, 0);
    while residual != 0 {
        let step = residual.signum() * residual.abs().min(10);
        let w = &mut widths[i % want.len()];
        if (lo..=hi).contains(&(*w + step)) {
            *w += step;
            residual -= step;
            stalled = 0;
        } else {
            stalled += 1;
            if stalled > want.len() {
                return None;
            }
        }
        i += 1;
    }
    Some(widths)
}

fn push_row(rooms: &mut Vec<PlanRoom>, types: &[RoomType], widths: &[i32], z0: i32, z1: i32) {
    let mut x = 0;
    for (&room_type, w) in types.iter().zip(widths) {
        let cl = IRect {
            x0: x,
            z0,
            x1: x + w,
            z1,
        };
        rooms.push(PlanRoom { room_type, cl });
        x += w;
    }
}

/// The public rooms sliced into a block left of x = 0 whose z span covers the hallway's end, so
/// one of them can take a door into it; a few draws of the block's shape are tried.
fn public_block(
    types: &[RoomType],
    hallway: &IRect,
    spec: &Spec,
    rng: &mut Rng,
) -> Option<Vec<PlanRoom>> {
    let mut public: Vec<RoomType> = [
        RoomType::Kitchen,
        RoomType::LivingRoom,
        RoomType::DiningRoom,
    ]
    .into_iter()
    .filter(|t| types.contains(t))
    .collect();
    if rng.chance(0.5) {
        public.reverse();
    }
    let leaves = leaves(&public, spec, rng);
    let area: f64 = leaves.iter().map(|l| l.area_cm2).sum();
    let (lo, hi) = (
        spec.min_side_cm + spec.wall_cm,
        spec.max_side_cm + spec.wall_cm,
    );
    for _ in 0..SHAPE_TRIES {
        let depth = round10((area * f64::from(rng.range_f32(1.0, 2.4))).sqrt()).max(hallway.d());
        let z0 = range10(rng, hallway.z1 - depth, hallway.z0);
        let width = round10(area / f64::from(depth)).clamp(lo, hi);
        let block = IRect {
            x0: -width,
            z0,
            x1: 0,
            z1: z0 + depth,
        };
        let (score, rects) = slice(block, &leaves, spec);
        let opens = rects
            .iter()
            .any(|r| shared_wall(0, hallway, 1, r).is_some_and(|w| w.fits_door(spec)));
        if score < INFEASIBLE && opens {
            return Some(zip_rooms(&leaves, rects).rooms);
        }
    }
    None
}
