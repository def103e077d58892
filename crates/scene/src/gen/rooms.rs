//! Which rooms a house has and how large each wants to be: a living room always, a kitchen
//! from two rooms on, bedrooms and bathrooms in about the ratio real homes have, and a hallway
//! once there are enough private rooms to need one.

use crate::{Rng, RoomType};

const MAX_BEDROOMS: usize = 4;
const MAX_BATHROOMS: usize = 3;
/// The most rooms the mix can make: the capped bedrooms and bathrooms, one of every other type.
pub(super) const MAX_ROOMS: usize = 12;

/// `n` room types (clamped to 1..=12): the fixed core first, then extras, the hallway last.
pub(super) fn choose_room_types(n: usize, rng: &mut Rng) -> Vec<RoomType> {
    let n = n.clamp(1, MAX_ROOMS);
    let hallway = n >= 6 || (n == 5 && rng.chance(0.6));
    let body = n - usize::from(hallway);
    let mut types = vec![RoomType::LivingRoom];
    if body >= 2 {
        types.push(RoomType::Kitchen);
    }
    if body == 3 {
        types.push(if rng.chance(0.6) {
            RoomType::Bedroom
        } else {
            RoomType::Bathroom
        });
    } else if body >= 4 {
        types.extend([RoomType::Bedroom, RoomType::Bathroom]);
    }
    while types.len() < body {
        types.push(extra_room(&types, rng));
    }
    if hallway {
        types.push(RoomType::Hallway);
    }
    types
}

/// One more room, weighted so bathrooms keep up with bedrooms (about one per two) and the
/// one-of-a-kind rooms come at most once.
fn extra_room(types: &[RoomType], rng: &mut Rng) -> RoomType {
    use RoomType::*;
    let count = |t: RoomType| types.iter().filter(|x| **x == t).count();
    let once = |t: RoomType, w: f64| if count(t) == 0 { w } else { 0.0 };
    let (beds, baths) = (count(Bedroom), count(Bathroom));
    let bath_weight = if baths >= MAX_BATHROOMS {
        0.0
    } else if 2 * baths < beds + 1 {
        2.5
    } else {
        0.5
    };
    let candidates = [Bedroom, Bathroom, DiningRoom, Office, Laundry];
    let weights = [
        if beds < MAX_BEDROOMS { 3.0 } else { 0.0 },
        bath_weight,
        once(DiningRoom, 2.0),
        once(Office, 1.2),
        once(Laundry, 0.8),
    ];
    rng.weighted(&weights).map_or(Bedroom, |i| candidates[i])
}

/// Rooms guests see, kept together at the front of a plan; the rest are private.
pub(super) fn is_public(t: RoomType) -> bool {
    matches!(
        t,
        RoomType::LivingRoom | RoomType::Kitchen | RoomType::DiningRoom
    )
}

/// The floor area inside the walls a room of this type aims for (m^2), drawn per room from
/// typical ranges of real homes.
pub(super) fn target_area_m2(t: RoomType, rng: &mut Rng) -> f32 {
    let (lo, hi) = match t {
        RoomType::LivingRoom => (18.0, 28.0),
        RoomType::Kitchen => (9.0, 14.0),
        RoomType::DiningRoom => (9.0, 13.0),
        RoomType::Bedroom => (10.0, 16.0),
        RoomType::Bathroom => (6.5, 8.5),
        RoomType::Office => (7.5, 11.0),
        RoomType::Laundry => (6.5, 8.0),
        RoomType::Hallway => (5.0, 9.0),
    };
    rng.range_f32(lo, hi)
}

/// The width a private room aims for along a hallway (m, inside the walls).
pub(super) fn target_width_m(t: RoomType, rng: &mut Rng) -> f32 {
    let (lo, hi) = match t {
        RoomType::Bedroom => (3.2, 4.2),
        RoomType::Bathroom => (2.5, 3.0),
        RoomType::Office => (2.6, 3.4),
        RoomType::Laundry => (2.5, 2.9),
        _ => (3.0, 4.0),
    };
    rng.range_f32(lo, hi)
}
