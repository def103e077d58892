//! The procedural house generator: a seed and a [`GenConfig`] make a furnished, single-storey
//! [`House`], byte for byte the same for the same seed on every platform.
//!
//! The stages follow ProcTHOR (Deitke et al., 2022, "ProcTHOR: Large-Scale Embodied AI Using
//! Procedural Generation"): choose which rooms the house has, lay out a floor plan, join every
//! room to every other through doorways, cut windows into the outer walls, build walls, floors
//! and ceilings as boxes, then furnish each room by its type.
//!
//! Plans are laid out in whole centimetres on the walls' centre lines, so that neighbouring
//! rooms share a line exactly and every box edge is the same `f32` wherever it is computed:
//! boxes then touch without overlapping. Each stage draws from its own [`Rng::derive`]d stream,
//! so furnishing one room differently leaves the plan and the other rooms as they were. When a
//! seed gives an unusable plan (rooms no doorway can join, a bathroom too cramped for its
//! toilet) the generator tries again with a seed derived from it, and after a few dozen tries
//! falls back to a plain row of rooms that always works.

mod ascii;
mod color;
mod config;
mod furnish;
mod plan;
mod rooms;
mod structure;
mod topology;

#[cfg(test)]
mod tests;

pub use ascii::ascii_plan;
pub use config::GenConfig;

use crate::{Aabb, Class, Door, House, Object, Rng, Room, RoomType, Solid};
use config::Spec;
use glam::Vec3;
use plan::Plan;
use topology::PlanDoor;

/// The generator's name and version, stored in every house it makes; bump it whenever the same
/// seed and config would give a different house.
pub const GENERATOR_VERSION: &str = "sasra-house-1";

/// Seeds tried before falling back to the row plan.
const MAX_ATTEMPTS: u64 = 48;

/// Labels of the independent random streams each attempt draws from.
mod stream {
    /// Drawn from the house seed itself; the rest from each attempt's seed.
    pub const ROOMS: u64 = 1;
    pub const PLAN: u64 = 2;
    pub const DOORS: u64 = 3;
    pub const WINDOWS: u64 = 4;
    pub const LOOKS: u64 = 5;
    pub const DOOR_LEAVES: u64 = 6;
    pub const SHELL: u64 = 7;
    /// Room `i` is furnished from stream `FURNISH + i`.
    pub const FURNISH: u64 = 100;
}

/// Generates the house for `seed`.
///
/// `cfg` should pass [`GenConfig::validate`]; values outside their ranges are clamped into them
/// rather than refused, so this never fails and never panics.
///
/// ```
/// use sasra_scene::gen::{generate, GenConfig};
/// let house = generate(7, &GenConfig::default());
/// assert!((3..=9).contains(&house.rooms.len()));
/// assert_eq!(house, generate(7, &GenConfig::default()));
/// ```
pub fn generate(seed: u64, cfg: &GenConfig) -> House {
    let spec = Spec::new(&cfg.clamped());
    let types = room_types_for(seed, &spec);
    (0..MAX_ATTEMPTS)
        .find_map(|attempt| attempt_house(seed, attempt, &types, &spec, Layout::Random))
        .or_else(|| attempt_house(seed, MAX_ATTEMPTS, &types, &spec, Layout::Row))
        .unwrap_or_else(|| empty_house(seed, &spec))
}

/// Which rooms the house for `seed` has; drawn once, so that retries change the plan but not
/// the rooms (retrying with new rooms would favour the room counts that lay out most easily).
fn room_types_for(seed: u64, spec: &Spec) -> Vec<RoomType> {
    let mut rng = Rng::derive(seed, stream::ROOMS);
    let room_count = rng.range_usize(spec.min_rooms, spec.max_rooms + 1);
    rooms::choose_room_types(room_count, &mut rng)
}

/// How an attempt lays out its rooms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layout {
    /// A random plan: a sliced rectangle, or a hallway with rooms either side.
    Random,
    /// The fallback: rooms in a row, each joined to the next (bathrooms in the middle too);
    /// furnished as far as it goes.
    Row,
}

/// One try at a house; `None` when the plan or an essential piece of furniture did not fit.
fn attempt_house(
    seed: u64,
    attempt: u64,
    types: &[RoomType],
    spec: &Spec,
    layout: Layout,
) -> Option<House> {
    let attempt_seed = Rng::derive(seed, attempt).next_u64();
    let stream = |label| Rng::derive(attempt_seed, label);
    let plan = match layout {
        Layout::Random => plan::random_plan(types, spec, &mut stream(stream::PLAN))?,
        Layout::Row => plan::row_plan(types, spec),
    };
    let walls = topology::shared_walls(&plan);
    let strict = layout == Layout::Random;
    let doors = topology::choose_doors(&plan, &walls, spec, strict, &mut stream(stream::DOORS))?;
    let windows = topology::choose_windows(&plan, &walls, spec, &mut stream(stream::WINDOWS));
    let looks = color::room_looks(&plan, &mut stream(stream::LOOKS));

    let mut b = Builder::default();
    let shell = structure::Shell {
        plan: &plan,
        doors: &doors,
        windows: &windows,
        looks: &looks,
    };
    let house_windows = shell.build(spec, &mut stream(stream::SHELL), &mut b);
    let furnished = furnish::furnish(&plan, &doors, &windows, spec, attempt_seed, &mut b);
    if !furnished && layout == Layout::Random {
        return None;
    }
    Some(House {
        seed,
        generator: GENERATOR_VERSION.into(),
        ceiling_height_m: spec.ceiling_m,
        rooms: house_rooms(&plan, spec),
        doors: doors.iter().map(|d| house_door(d, spec)).collect(),
        windows: house_windows,
        objects: b.objects,
        solids: b.solids,
    })
}

/// A house with nothing in it; only reached if even the row plan fails, which a clamped config
/// rules out, but `generate` must return something either way.
fn empty_house(seed: u64, spec: &Spec) -> House {
    House {
        seed,
        generator: GENERATOR_VERSION.into(),
        ceiling_height_m: spec.ceiling_m,
        rooms: Vec::new(),
        doors: Vec::new(),
        windows: Vec::new(),
        objects: Vec::new(),
        solids: Vec::new(),
    }
}

fn house_rooms(plan: &Plan, spec: &Spec) -> Vec<Room> {
    plan.rooms
        .iter()
        .enumerate()
        .map(|(id, r)| Room {
            id,
            room_type: r.room_type,
            rect: r.interior(spec).to_rect(),
        })
        .collect()
}

fn house_door(d: &PlanDoor, spec: &Spec) -> Door {
    let along_m = (plan::m(d.a0_cm) + plan::m(d.a1_cm)) * 0.5;
    let line_m = plan::m(d.line_cm);
    let center = if d.along_x {
        Vec3::new(along_m, 0.0, line_m)
    } else {
        Vec3::new(line_m, 0.0, along_m)
    };
    Door {
        rooms: [Some(d.rooms[0]), Some(d.rooms[1])],
        center,
        width_m: plan::m(d.a1_cm - d.a0_cm),
        height_m: spec.door_height_m,
        wall_along_x: d.along_x,
    }
}

/// Collects the solids and objects of a house as its stages make them, handing out instance
/// ids in order from 1.
#[derive(Debug, Default)]
struct Builder {
    solids: Vec<Solid>,
    objects: Vec<Object>,
    last_instance: u32,
}

impl Builder {
    /// A fresh instance id.
    fn instance(&mut self) -> u32 {
        self.last_instance += 1;
        self.last_instance
    }

    fn solid(&mut self, aabb: Aabb, class: Class, instance: u32, color: [u8; 3]) {
        self.solids.push(Solid {
            aabb,
            class,
            instance,
            color,
        });
    }
}
