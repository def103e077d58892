//! The generator's knobs, their valid ranges, and the same values resolved into the units the
//! stages work in (whole centimetres for the plan).

use super::rooms::MAX_ROOMS;
use serde::{Deserialize, Serialize};

/// What kind of houses [`generate`](super::generate) makes. Lengths are metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GenConfig {
    /// Fewest rooms a house has, a hallway included (1..=12).
    pub min_rooms: usize,
    /// Most rooms a house has, a hallway included (`min_rooms`..=12).
    pub max_rooms: usize,
    /// Height of every ceiling above the floor.
    pub ceiling_height_m: f32,
    /// Width of a doorway's opening.
    pub door_width_m: f32,
    /// Height of a doorway's opening; a lintel fills the wall above it.
    pub door_height_m: f32,
    /// Least wall left between a doorway and the corner of its wall, so door frames have
    /// something to stand on; a shared wall shorter than `door_width_m` plus two margins gets no
    /// door.
    pub door_margin_m: f32,
    /// Thickness of every wall, inner and outer.
    pub wall_thickness_m: f32,
    /// Shortest side of a room's floor inside its walls (hallways excepted).
    pub min_room_side_m: f32,
    /// Longest side of a room's floor inside its walls (hallways excepted).
    pub max_room_side_m: f32,
    /// Narrowest hallway, inside its walls.
    pub min_hallway_width_m: f32,
    /// Widest hallway, inside its walls.
    pub max_hallway_width_m: f32,
    /// Height of a window's sill above the floor in living rooms and bedrooms (kitchens and
    /// bathrooms raise theirs over counters and for privacy).
    pub window_sill_m: f32,
    /// Height of the top of every window's opening.
    pub window_top_m: f32,
    /// Depth of the floor kept free of furniture in front of each doorway, on both sides.
    pub door_clearance_m: f32,
    /// Most of a room's floor that furniture standing on it may cover (0..1).
    pub max_floor_cover_fraction: f32,
    /// Most doorways a house gets beyond the fewest that join all its rooms.
    pub extra_doors: usize,
    /// Whether doorways get an open door leaf, flat against the wall beside them.
    pub door_leaves: bool,
}

impl Default for GenConfig {
    fn default() -> GenConfig {
        GenConfig {
            min_rooms: 3,
            max_rooms: 9,
            ceiling_height_m: 2.5,
            door_width_m: 0.9,
            door_height_m: 2.05,
            door_margin_m: 0.3,
            wall_thickness_m: 0.1,
            min_room_side_m: 2.5,
            max_room_side_m: 6.0,
            min_hallway_width_m: 1.5,
            max_hallway_width_m: 1.8,
            window_sill_m: 0.9,
            window_top_m: 2.1,
            door_clearance_m: 1.0,
            max_floor_cover_fraction: 0.35,
            extra_doors: 2,
            door_leaves: true,
        }
    }
}

/// The ranges a config's values must lie in; some bounds follow from other fields, so each
/// range is computed from the config being checked (or clamped, in the same order).
struct Ranges;

impl Ranges {
    const ROOMS: (usize, usize) = (1, MAX_ROOMS);
    const CEILING_M: (f32, f32) = (2.3, 5.0);
    const WALL_M: (f32, f32) = (0.06, 0.4);
    const DOOR_WIDTH_M: (f32, f32) = (0.6, 1.6);
    const DOOR_MARGIN_M: (f32, f32) = (0.1, 1.0);
    const EXTRA_DOORS: (usize, usize) = (0, 6);
    const CLEARANCE_M: (f32, f32) = (0.5, 1.5);
    const COVER: (f32, f32) = (0.1, 0.6);
    /// Rooms smaller than this cannot hold a bed and still be walked through.
    const SMALLEST_ROOM_M: f32 = 2.2;
    const LARGEST_ROOM_M: f32 = 12.0;

    fn door_height_m(c: &GenConfig) -> (f32, f32) {
        (1.8, c.ceiling_height_m - 0.1)
    }
    /// A door must fit in any wall of any room.
    fn min_side_m(c: &GenConfig) -> (f32, f32) {
        let lo = Ranges::SMALLEST_ROOM_M.max(c.door_width_m + 2.0 * c.door_margin_m);
        (lo, Ranges::LARGEST_ROOM_M - 0.5)
    }
    fn max_side_m(c: &GenConfig) -> (f32, f32) {
        (c.min_room_side_m + 0.5, Ranges::LARGEST_ROOM_M)
    }
    /// A door must fit in a hallway's end wall; a hallway is narrower than a room.
    fn min_hallway_m(c: &GenConfig) -> (f32, f32) {
        (c.door_width_m + 2.0 * c.door_margin_m, c.min_room_side_m)
    }
    fn max_hallway_m(c: &GenConfig) -> (f32, f32) {
        (c.min_hallway_width_m, c.min_room_side_m)
    }
    fn sill_m(c: &GenConfig) -> (f32, f32) {
        (0.3, c.ceiling_height_m - 0.6)
    }
    fn window_top_m(c: &GenConfig) -> (f32, f32) {
        (c.window_sill_m + 0.3, c.ceiling_height_m - 0.1)
    }
}

/// Slack in range checks, so bounds computed from other fields (1.2 + 2 * 0.3) do not refuse
/// the value they equal on paper.
const SLACK: f32 = 1e-4;

fn check_f32(name: &str, value: f32, (lo, hi): (f32, f32)) -> Result<(), String> {
    if value.is_finite() && (lo - SLACK..=hi + SLACK).contains(&value) {
        Ok(())
    } else {
        Err(format!("{name} is {value}; expected {lo} to {hi}"))
    }
}

fn check_usize(name: &str, value: usize, (lo, hi): (usize, usize)) -> Result<(), String> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!("{name} is {value}; expected {lo} to {hi}"))
    }
}

/// `value` within `lo..=hi`, `lo` for a non-finite value.
fn clamp_f32(value: f32, (lo, hi): (f32, f32)) -> f32 {
    if value.is_finite() {
        value.max(lo).min(hi)
    } else {
        lo
    }
}

impl GenConfig {
    /// Checks that every value lies in its range, naming the first that does not.
    ///
    /// ```
    /// use sasra_scene::gen::GenConfig;
    /// assert!(GenConfig::default().validate().is_ok());
    /// let bad = GenConfig { min_rooms: 5, max_rooms: 4, ..GenConfig::default() };
    /// assert!(bad.validate().unwrap_err().contains("max_rooms"));
    /// ```
    pub fn validate(&self) -> Result<(), String> {
        check_usize("min_rooms", self.min_rooms, Ranges::ROOMS)?;
        check_usize(
            "max_rooms",
            self.max_rooms,
            (self.min_rooms, Ranges::ROOMS.1),
        )?;
        check_f32("ceiling_height_m", self.ceiling_height_m, Ranges::CEILING_M)?;
        check_f32("wall_thickness_m", self.wall_thickness_m, Ranges::WALL_M)?;
        check_f32("door_width_m", self.door_width_m, Ranges::DOOR_WIDTH_M)?;
        check_f32(
            "door_height_m",
            self.door_height_m,
            Ranges::door_height_m(self),
        )?;
        check_f32("door_margin_m", self.door_margin_m, Ranges::DOOR_MARGIN_M)?;
        check_f32(
            "min_room_side_m",
            self.min_room_side_m,
            Ranges::min_side_m(self),
        )?;
        check_f32(
            "max_room_side_m",
            self.max_room_side_m,
            Ranges::max_side_m(self),
        )?;
        check_f32(
            "min_hallway_width_m",
            self.min_hallway_width_m,
            Ranges::min_hallway_m(self),
        )?;
        check_f32(
            "max_hallway_width_m",
            self.max_hallway_width_m,
            Ranges::max_hallway_m(self),
        )?;
        check_f32("window_sill_m", self.window_sill_m, Ranges::sill_m(self))?;
        check_f32(
            "window_top_m",
            self.window_top_m,
            Ranges::window_top_m(self),
        )?;
        check_f32(
            "door_clearance_m",
            self.door_clearance_m,
            Ranges::CLEARANCE_M,
        )?;
        check_f32(
            "max_floor_cover_fraction",
            self.max_floor_cover_fraction,
            Ranges::COVER,
        )?;
        check_usize("extra_doors", self.extra_doors, Ranges::EXTRA_DOORS)
    }

    /// This config with every value clamped into its range, in the order `validate` checks
    /// them, so the result always validates.
    pub(super) fn clamped(&self) -> GenConfig {
        let mut c = self.clone();
        c.min_rooms = c.min_rooms.clamp(Ranges::ROOMS.0, Ranges::ROOMS.1);
        c.max_rooms = c.max_rooms.clamp(c.min_rooms, Ranges::ROOMS.1);
        c.ceiling_height_m = clamp_f32(c.ceiling_height_m, Ranges::CEILING_M);
        c.wall_thickness_m = clamp_f32(c.wall_thickness_m, Ranges::WALL_M);
        c.door_width_m = clamp_f32(c.door_width_m, Ranges::DOOR_WIDTH_M);
        c.door_height_m = clamp_f32(c.door_height_m, Ranges::door_height_m(&c));
        c.door_margin_m = clamp_f32(c.door_margin_m, Ranges::DOOR_MARGIN_M);
        c.min_room_side_m = clamp_f32(c.min_room_side_m, Ranges::min_side_m(&c));
        c.max_room_side_m = clamp_f32(c.max_room_side_m, Ranges::max_side_m(&c));
        c.min_hallway_width_m = clamp_f32(c.min_hallway_width_m, Ranges::min_hallway_m(&c));
        c.max_hallway_width_m = clamp_f32(c.max_hallway_width_m, Ranges::max_hallway_m(&c));
        c.window_sill_m = clamp_f32(c.window_sill_m, Ranges::sill_m(&c));
        c.window_top_m = clamp_f32(c.window_top_m, Ranges::window_top_m(&c));
        c.door_clearance_m = clamp_f32(c.door_clearance_m, Ranges::CLEARANCE_M);
        c.max_floor_cover_fraction = clamp_f32(c.max_floor_cover_fraction, Ranges::COVER);
        c.extra_doors = c
            .extra_doors
            .clamp(Ranges::EXTRA_DOORS.0, Ranges::EXTRA_DOORS.1);
        c
    }
}

/// A valid config resolved for the stages: plan lengths in whole centimetres (rounded, so that
/// shared walls line up exactly), heights in metres.
#[derive(Clone, Debug)]
pub(super) struct Spec {
    pub min_rooms: usize,
    pub max_rooms: usize,
    pub wall_cm: i32,
    pub half_wall_cm: i32,
    pub door_cm: i32,
    pub door_margin_cm: i32,
    /// Room sides inside the walls.
    pub min_side_cm: i32,
    pub max_side_cm: i32,
    /// Hallway widths inside the walls.
    pub min_hall_cm: i32,
    pub max_hall_cm: i32,
    pub ceiling_m: f32,
    pub door_height_m: f32,
    pub window_sill_m: f32,
    pub window_top_m: f32,
    pub door_clearance_m: f32,
    pub max_floor_cover_fraction: f32,
    pub extra_doors: usize,
    pub door_leaves: bool,
}

impl Spec {
    /// Resolves a config that passed [`GenConfig::validate`] (or came from `clamped`).
    pub fn new(c: &GenConfig) -> Spec {
        let half_wall_cm = (c.wall_thickness_m * 50.0).round().max(1.0) as i32;
        let cm = |m: f32| (m * 100.0).round() as i32;
        let min_side_cm = cm(c.min_room_side_m);
        let min_hall_cm = cm(c.min_hallway_width_m);
        Spec {
            min_rooms: c.min_rooms,
            max_rooms: c.max_rooms,
            wall_cm: 2 * half_wall_cm,
            half_wall_cm,
            door_cm: cm(c.door_width_m),
            door_margin_cm: cm(c.door_margin_m),
            min_side_cm,
            max_side_cm: cm(c.max_room_side_m).max(min_side_cm),
            min_hall_cm,
            max_hall_cm: cm(c.max_hallway_width_m).max(min_hall_cm),
            ceiling_m: c.ceiling_height_m,
            door_height_m: c.door_height_m,
            window_sill_m: c.window_sill_m,
            window_top_m: c.window_top_m,
            door_clearance_m: c.door_clearance_m,
            max_floor_cover_fraction: c.max_floor_cover_fraction,
            extra_doors: c.extra_doors,
            door_leaves: c.door_leaves,
        }
    }
}
