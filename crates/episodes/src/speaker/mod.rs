//! The rule-based speaker: from a path and its house, an instruction naming what a person
//! would — the room left, the turns, the doorways taken, the rooms entered, landmarks passed
//! with what they look like, and the object the goal is beside ("Exit the bedroom and turn
//! left. Take the second door on your right into the hallway, walk past the tall green plant
//! and stop next to the white sink in the bathroom.").
//!
//! Everything said is measured from the house and the route (`facts`): names fit an object's
//! class, room and measurements (`look`), colours come from its solids, sides from the route's
//! heading where it passes. How it is said is drawn from tables of phrasings (`phrases`,
//! `turn`): `compose` drafts each instruction at several detail levels and keeps one near a
//! length drawn like R2R's, so one path gets several different instructions and their lengths
//! spread as R2R's do. Every word is in the VLN-CE R2R vocabulary (a test tokenises every table
//! entry and many instructions); `tests/speaker_truth.rs` checks, reading the words alone, that
//! what an instruction names lies along its route in the order named.

mod compose;
mod facts;
mod look;
mod phrases;
mod turn;

#[cfg(test)]
mod tests;

use crate::PathSample;
use sasra_scene::{Class, House, Rng};
use std::collections::BTreeSet;

/// The word a person calls an object of this class, `None` for classes nobody would walk to
/// (walls, cushions, lamps, "misc"); the path sampler draws goals among the named classes.
/// The speaker itself names an object by its class, room and size ("coffee table").
///
/// ```
/// use sasra_scene::Class;
/// use sasra_episodes::speaker::object_name;
/// assert_eq!(object_name(Class::TV_MONITOR), Some("tv"));
/// assert_eq!(object_name(Class::WALL), None);
/// ```
pub fn object_name(class: Class) -> Option<&'static str> {
    Some(match class {
        Class::CHAIR => "chair",
        Class::TABLE => "table",
        Class::PICTURE => "picture",
        Class::CABINET => "cabinet",
        Class::SOFA => "couch",
        Class::BED => "bed",
        Class::CHEST_OF_DRAWERS => "dresser",
        Class::PLANT => "plant",
        Class::SINK => "sink",
        Class::TOILET => "toilet",
        Class::STOOL => "stool",
        Class::TOWEL => "towel",
        Class::MIRROR => "mirror",
        Class::TV_MONITOR => "tv",
        Class::SHOWER => "shower",
        Class::BATHTUB => "bathtub",
        Class::COUNTER => "counter",
        Class::FIREPLACE => "fireplace",
        Class::SHELVING => "shelves",
        Class::SEATING => "bench",
        Class::GYM_EQUIPMENT => "exercise equipment",
        Class::APPLIANCES => "fridge",
        _ => return None,
    })
}

/// Every name the speaker may call a thing by (objects and windows, singular and plural), so
/// a reader of its instructions can check that it knows them all.
///
/// ```
/// let names = sasra_episodes::speaker::thing_names();
/// assert!(names.contains(&"coffee table") && names.contains(&"windows"));
/// ```
pub fn thing_names() -> Vec<&'static str> {
    let mut out: Vec<&str> = look::ALL_NAMES
        .iter()
        .flat_map(|t| t.iter().flat_map(|n| [n.one, n.many]))
        .filter(|n| !n.is_empty())
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Writes one instruction for `path` through `house`.
pub fn describe(house: &House, path: &PathSample, rng: &mut Rng) -> String {
    compose::instruction(&facts::gather(house, path), &BTreeSet::new(), rng)
}

/// `n` instructions for `path`, each different from the ones before where the phrasings
/// allow, and worded with words the ones before did not use where it can.
pub fn describe_n(house: &House, path: &PathSample, n: usize, rng: &mut Rng) -> Vec<String> {
    let facts = facts::gather(house, path);
    let mut out: Vec<String> = Vec::with_capacity(n);
    let mut said: BTreeSet<String> = BTreeSet::new();
    for _ in 0..n {
        let mut text = compose::instruction(&facts, &said, rng);
        for _ in 0..8 {
            if !out.contains(&text) {
                break;
            }
            text = compose::instruction(&facts, &said, rng);
        }
        said.extend(compose::words(&text.to_lowercase()).map(String::from));
        out.push(text);
    }
    out
}
