//! The shell of the house as boxes: a floor slab and a ceiling slab per room, walls with their
//! doorway lintels, window sills, lintels and panes.
//!
//! Walls are cut from a grid whose lines are every edge in the plan (each room's centre-line
//! rectangle, half a wall either side of it, every opening). Each cell of wall is owned by the
//! room on its side of the centre line (outside the house, by the facade), so a wall between
//! two rooms is two half-thickness boxes painted in each room's colour, and no two cells
//! overlap. Cells with the same owner and opening merge into as few boxes as a greedy sweep
//! finds.

use super::color::{mix, tone, RoomLook, FACADE, GLASS};
use super::config::Spec;
use super::plan::{m, IRect, Plan, Side};
use super::topology::{PlanDoor, PlanWindow};
use super::Builder;
use crate::{Aabb, Class, Rng, Window};
use glam::Vec3;

/// Thickness of the floor and ceiling slabs.
const SLAB_M: f32 = 0.1;
/// Half the thickness of a window pane, in centimetres.
const HALF_PANE_CM: i32 = 1;
/// How far a window's sill board reaches into the room and past the opening's sides (cm).
const BOARD_CM: i32 = 5;
const BOARD_THICKNESS_M: f32 = 0.03;
const BOARD_WHITE: [u8; 3] = [238, 236, 230];
/// Window frames: bar width and how far either side of the wall's centre line they reach (cm).
const FRAME_CM: i32 = 5;
const HALF_FRAME_DEPTH_CM: i32 = 3;
const FRAME_M: f32 = 0.05;
/// Windows at least this wide (cm) get a mullion down the middle.
const MULLION_FROM_CM: i32 = 120;
/// Skirting boards: how far they stand off the wall (cm), how high they are, and how far they
/// stop short of a doorway (cm), leaving room for its trim.
pub(super) const SKIRT_CM: i32 = 1;
const SKIRT_HEIGHT_M: f32 = 0.08;
const SKIRT_DOOR_GAP_CM: i32 = 8;

/// Who a cell of wall belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Owner {
    Room(usize),
    Facade,
}

/// What a cell of wall has cut through it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cut {
    Solid,
    Door,
    Window(usize),
}

type Label = (Owner, Cut);

/// What the shell is built from.
pub(super) struct Shell<'a> {
    pub plan: &'a Plan,
    pub doors: &'a [PlanDoor],
    pub windows: &'a [PlanWindow],
    pub looks: &'a [RoomLook],
}

impl Shell<'_> {
    /// Builds floors, ceilings, walls, skirting and windows into `b`; returns the house's
    /// windows. `rng` varies the glass and frame colours.
    pub fn build(&self, spec: &Spec, rng: &mut Rng, b: &mut Builder) -> Vec<Window> {
        let wall_instances = self.slabs(spec, b);
        for (r, look) in self.looks.iter().enumerate() {
            let trim = mix(look.wall, BOARD_WHITE, 0.7);
            for aabb in skirting(self.plan, r, self.doors, spec) {
                b.solid(aabb, Class::WALL, wall_instances[r], trim);
            }
        }
        let facade_instance = b.instance();
        let grid = WallGrid::new(self.plan, self.doors, self.windows, spec);
        for (cells, (owner, cut)) in grid.merged() {
            let (instance, color) = match owner {
                Owner::Room(r) => (wall_instances[r], self.looks[r].wall),
                Owner::Facade => (facade_instance, FACADE),
            };
            for (y0, y1) in self.wall_heights(cut, spec) {
                b.solid(box_cm(&cells, y0, y1), Class::WALL, instance, color);
            }
        }
        self.windows
            .iter()
            .map(|w| glaze(w, spec, rng, b))
            .collect()
    }

    /// Floor and ceiling slabs per room, each its own instance; returns each room's wall
    /// instance.
    fn slabs(&self, spec: &Spec, b: &mut Builder) -> Vec<u32> {
        let mut wall_instances = Vec::with_capacity(self.plan.rooms.len());
        for (r, look) in self.plan.rooms.iter().zip(self.looks) {
            let floor = b.instance();
            b.solid(box_cm(&r.cl, -SLAB_M, 0.0), Class::FLOOR, floor, look.floor);
            let ceiling = b.instance();
            let (y0, y1) = (spec.ceiling_m, spec.ceiling_m + SLAB_M);
            b.solid(box_cm(&r.cl, y0, y1), Class::CEILING, ceiling, look.ceiling);
            wall_instances.push(b.instance());
        }
        wall_instances
    }

    /// The heights a wall cell is solid between: all the way up, above a doorway, or below and
    /// above a window.
    fn wall_heights(&self, cut: Cut, spec: &Spec) -> Vec<(f32, f32)> {
        let top = spec.ceiling_m;
        match cut {
            Cut::Solid => vec![(0.0, top)],
            Cut::Door => vec![(spec.door_height_m, top)],
            Cut::Window(w) => {
                let win = &self.windows[w];
                vec![(0.0, win.sill_m), (win.top_m, top)]
            }
        }
    }
}

/// A window's frame and panes in its opening and its sill board inside the room, all one
/// instance; the house's record of it spans the opening.
fn glaze(w: &PlanWindow, spec: &Spec, rng: &mut Rng, b: &mut Builder) -> Window {
    let instance = b.instance();
    let glass = tone(Class::WINDOW, GLASS, rng);
    let frame = tone(Class::WINDOW, BOARD_WHITE, rng);
    let mut aabb = Aabb::empty();
    for (part, is_glass) in window_parts(w, spec) {
        aabb = aabb.union(&part);
        b.solid(
            part,
            Class::WINDOW,
            instance,
            if is_glass { glass } else { frame },
        );
    }
    b.solid(window_board(w, spec), Class::WINDOW, instance, frame);
    Window {
        room: w.room,
        aabb,
        instance,
    }
}

/// The sill board inside a window: flat on the wall under the opening, a little wider than it.
/// Furnishing treats it as already placed.
pub(super) fn window_board(w: &PlanWindow, spec: &Spec) -> Aabb {
    let face = spec.half_wall_cm;
    let (a0, a1) = (w.a0_cm - BOARD_CM, w.a1_cm + BOARD_CM);
    let (c0, c1) = match w.side {
        Side::MinZ | Side::MinX => (w.line_cm + face, w.line_cm + face + BOARD_CM),
        Side::MaxZ | Side::MaxX => (w.line_cm - face - BOARD_CM, w.line_cm - face),
    };
    let rect = if w.side.along_x() {
        IRect {
            x0: a0,
            z0: c0,
            x1: a1,
            z1: c1,
        }
    } else {
        IRect {
            x0: c0,
            z0: a0,
            x1: c1,
            z1: a1,
        }
    };
    box_cm(&rect, w.sill_m - BOARD_THICKNESS_M, w.sill_m)
}

/// A window's frame bars and panes in its opening (`true` for glass): jambs, rails, a mullion
/// in wide windows, and a pane either side of it, the panes thinner than the frame.
fn window_parts(w: &PlanWindow, spec: &Spec) -> Vec<(Aabb, bool)> {
    let (a0, a1) = (w.a0_cm, w.a1_cm);
    let (y0, y1) = (w.sill_m, w.top_m);
    let (in0, in1) = (y0 + FRAME_M, y1 - FRAME_M);
    let frame_depth = HALF_FRAME_DEPTH_CM.min(spec.half_wall_cm);
    let at = |s0: i32, s1: i32, half: i32, lo: f32, hi: f32| {
        let r = if w.side.along_x() {
            IRect {
                x0: s0,
                z0: w.line_cm - half,
                x1: s1,
                z1: w.line_cm + half,
            }
        } else {
            IRect {
                x0: w.line_cm - half,
                z0: s0,
                x1: w.line_cm + half,
                z1: s1,
            }
        };
        box_cm(&r, lo, hi)
    };
    let bar = |s0, s1, lo, hi| (at(s0, s1, frame_depth, lo, hi), false);
    let (f0, f1) = (a0 + FRAME_CM, a1 - FRAME_CM);
    let mut parts = vec![
        bar(a0, f0, y0, y1),
        bar(f1, a1, y0, y1),
        bar(f0, f1, y0, in0),
        bar(f0, f1, in1, y1),
    ];
    let mut glass = vec![(f0, f1)];
    if a1 - a0 >= MULLION_FROM_CM {
        let c = (a0 + a1) / 2;
        parts.push(bar(c - 2, c + 2, in0, in1));
        glass = vec![(f0, c - 2), (c + 2, f1)];
    }
    parts.extend(
        glass
            .into_iter()
            .map(|(s0, s1)| (at(s0, s1, HALF_PANE_CM, in0, in1), true)),
    );
    parts
}

/// The skirting boards of room `r`: along every wall of the room, standing off it by
/// `SKIRT_CM`, except across its doorways and their trim. Walls along x own the corners.
/// Furnishing treats them as already placed and keeps furniture off the wall by as much.
pub(super) fn skirting(plan: &Plan, r: usize, doors: &[PlanDoor], spec: &Spec) -> Vec<Aabb> {
    let room = &plan.rooms[r];
    let inner = room.interior(spec);
    let mut boxes = Vec::new();
    for side in Side::ALL {
        let (face, a, b) = side.extent(&inner);
        let (a, b) = if side.along_x() {
            (a, b)
        } else {
            (a + SKIRT_CM, b - SKIRT_CM)
        };
        let mut cuts: Vec<(i32, i32)> = doors
            .iter()
            .filter(|d| Side::of(&room.cl, d.along_x, d.line_cm) == Some(side))
            .filter(|d| d.rooms.contains(&r))
            .map(|d| (d.a0_cm - SKIRT_DOOR_GAP_CM, d.a1_cm + SKIRT_DOOR_GAP_CM))
            .collect();
        cuts.sort_unstable();
        let (c0, c1) = match side {
            Side::MinZ | Side::MinX => (face, face + SKIRT_CM),
            Side::MaxZ | Side::MaxX => (face - SKIRT_CM, face),
        };
        let mut start = a;
        for (s0, s1) in cuts.into_iter().chain([(b, b)]) {
            if s0.min(b) > start {
                let rect = if side.along_x() {
                    IRect {
                        x0: start,
                        z0: c0,
                        x1: s0.min(b),
                        z1: c1,
                    }
                } else {
                    IRect {
                        x0: c0,
                        z0: start,
                        x1: c1,
                        z1: s0.min(b),
                    }
                };
                boxes.push(box_cm(&rect, 0.0, SKIRT_HEIGHT_M));
            }
            start = start.max(s1);
        }
    }
    boxes
}

/// A plan rectangle raised from `y0` to `y1` (metres).
fn box_cm(r: &IRect, y0: f32, y1: f32) -> Aabb {
    Aabb {
        min: Vec3::new(m(r.x0), y0, m(r.z0)),
        max: Vec3::new(m(r.x1), y1, m(r.z1)),
    }
}

/// The plan cut into cells along every edge it has, each cell of wall labelled.
struct WallGrid {
    xs: Vec<i32>,
    zs: Vec<i32>,
    labels: Vec<Option<Label>>,
}

impl WallGrid {
    fn new(plan: &Plan, doors: &[PlanDoor], windows: &[PlanWindow], spec: &Spec) -> WallGrid {
        let h = spec.half_wall_cm;
        let door_rects: Vec<IRect> = doors.iter().map(|d| d.opening(spec)).collect();
        let window_rects: Vec<IRect> = windows.iter().map(|w| w.opening(spec)).collect();
        let mut xs = Vec::new();
        let mut zs = Vec::new();
        for r in &plan.rooms {
            for c in [r.cl.x0, r.cl.x1] {
                xs.extend([c - h, c, c + h]);
            }
            for c in [r.cl.z0, r.cl.z1] {
                zs.extend([c - h, c, c + h]);
            }
        }
        for o in door_rects.iter().chain(&window_rects) {
            xs.extend([o.x0, o.x1]);
            zs.extend([o.z0, o.z1]);
        }
        for v in [&mut xs, &mut zs] {
            v.sort_unstable();
            v.dedup();
        }
        let (nx, nz) = (xs.len().saturating_sub(1), zs.len().saturating_sub(1));
        let mut labels = Vec::with_capacity(nx * nz);
        for j in 0..nz {
            for i in 0..nx {
                let x2 = i64::from(xs[i]) + i64::from(xs[i + 1]);
                let z2 = i64::from(zs[j]) + i64::from(zs[j + 1]);
                labels.push(label(plan, &door_rects, &window_rects, spec, x2, z2));
            }
        }
        WallGrid { xs, zs, labels }
    }

    fn nx(&self) -> usize {
        self.xs.len().saturating_sub(1)
    }

    /// The wall cells merged greedily into rectangles of one label: each run along x as far as it
    /// goes, then down z while the next row has the same run.
    fn merged(&self) -> Vec<(IRect, Label)> {
        let (nx, nz) = (self.nx(), self.zs.len().saturating_sub(1));
        let at = |i: usize, j: usize| self.labels[j * nx + i];
        let mut used = vec![false; nx * nz];
        let mut boxes = Vec::new();
        for j in 0..nz {
            for i in 0..nx {
                let Some(lab) = at(i, j).filter(|_| !used[j * nx + i]) else {
                    continue;
                };
                let same = |i: usize, j: usize| at(i, j) == Some(lab) && !used[j * nx + i];
                let i1 = (i..nx).find(|&k| !same(k, j)).unwrap_or(nx);
                let j1 = (j + 1..nz)
                    .find(|&row| !(i..i1).all(|k| same(k, row)))
                    .unwrap_or(nz);
                for row in j..j1 {
                    used[row * nx + i..row * nx + i1].fill(true);
                }
                let rect = IRect {
                    x0: self.xs[i],
                    z0: self.zs[j],
                    x1: self.xs[i1],
                    z1: self.zs[j1],
                };
                boxes.push((rect, lab));
            }
        }
        boxes
    }
}

/// What the cell centred on the doubled point `(x2, z2)` is: nothing (a room's floor, or
/// outside), or wall with its owner and what is cut through it.
fn label(
    plan: &Plan,
    doors: &[IRect],
    windows: &[IRect],
    spec: &Spec,
    x2: i64,
    z2: i64,
) -> Option<Label> {
    let h = spec.half_wall_cm;
    let rooms = &plan.rooms;
    if rooms.iter().any(|r| r.cl.grown(-h).holds2(x2, z2)) {
        return None;
    }
    let owner = match rooms.iter().position(|r| r.cl.holds2(x2, z2)) {
        Some(r) => Owner::Room(r),
        None if rooms.iter().any(|r| r.cl.grown(h).holds2(x2, z2)) => Owner::Facade,
        None => return None,
    };
    let cut = if doors.iter().any(|d| d.holds2(x2, z2)) {
        Cut::Door
    } else if let Some(w) = windows.iter().position(|w| w.holds2(x2, z2)) {
        Cut::Window(w)
    } else {
        Cut::Solid
    };
    Some((owner, cut))
}
