//! What a person calls an object and what they see of it, from the house's own data: a name
//! that fits its class, the room it stands in and its measurements ("coffee table" for a low
//! table, "nightstand" for a small chest of drawers, "fridge" for a tall kitchen appliance), its
//! colour where most of its surface is clearly one colour (from its solids' colours), and size
//! words where its measurements stand out. [`names`] holds the names, [`colour`] the colours.

mod colour;
mod names;

pub(super) use colour::colour_name;
#[cfg(test)]
pub(super) use colour::ALL_COLOURS;
pub(super) use names::{Name, ALL_NAMES};

use colour::{LIGHT_GREY, SILVER};
use names::{names, WINDOW};
use sasra_scene::{Aabb, Class, Object, RoomType, Solid, Window};

/// What a person sees of one object.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Look {
    pub class: Class,
    /// Names, most common first; any of them is right.
    pub names: &'static [Name],
    /// Words for its colour, empty when no one colour is clear.
    pub colour: &'static [&'static str],
    /// Size and shape words true of it, empty when it is ordinary.
    pub size: Vec<&'static str>,
    /// Hung on a wall (a picture, a mirror), so "on the wall" is true of it.
    pub on_wall: bool,
    /// Hung from the ceiling (a lamp), so one walks under it.
    pub overhead: bool,
}

/// An object's box measured as a person sees it: the long and short sides of its footprint,
/// its height and how high its bottom is off the floor (m).
#[derive(Clone, Copy, Debug)]
pub(super) struct Measure {
    pub long: f32,
    pub short: f32,
    pub height: f32,
    pub bottom: f32,
}

impl Measure {
    fn of(aabb: &Aabb) -> Measure {
        let s = aabb.size();
        Measure {
            long: s.x.max(s.z),
            short: s.x.min(s.z),
            height: s.y,
            bottom: aabb.min.y,
        }
    }
}

/// Size words true of an object of `class` so measured, and of no ordinary one.
fn size_words(class: Class, m: Measure) -> Vec<&'static str> {
    let mut out = Vec::new();
    let mut add = |cond: bool, words: &[&'static str]| {
        if cond {
            out.extend_from_slice(words);
        }
    };
    match class {
        Class::BED => {
            add(m.short >= 1.35, &["double", "large", "big"]);
            add(m.short <= 1.0, &["single", "small", "twin"]);
        }
        Class::SOFA => {
            add(m.long >= 2.0, &["large", "long", "big"]);
            add(m.long <= 1.5, &["small", "little"]);
        }
        Class::TABLE if m.height >= 0.6 => {
            add(m.long >= 1.6, &["long", "large", "big"]);
            add(m.long <= 0.95, &["small", "little"]);
            add(m.long / m.short.max(0.01) < 1.12, &["square"]);
            add(m.long / m.short.max(0.01) > 1.5, &["rectangular"]);
        }
        Class::PICTURE => {
            add(m.long >= 0.85, &["large", "big"]);
            add(m.long <= 0.5, &["small", "little"]);
        }
        Class::CABINET | Class::SHELVING => {
            add(m.bottom < 0.05 && m.height >= 1.8, &["tall"]);
            add(
                m.bottom < 0.05 && m.height >= 1.6 && m.long <= 0.9,
                &["narrow"],
            );
            add(m.long >= 1.6, &["long", "wide"]);
        }
        Class::CHEST_OF_DRAWERS => {
            add(m.long >= 1.1, &["large", "wide"]);
            add(m.long > 0.5 && m.height <= 0.85, &["low", "short"]);
        }
        Class::PLANT if m.height >= 0.5 => {
            add(m.height >= 1.25, &["tall", "large", "big"]);
            add(m.height <= 0.85, &["small", "little"]);
        }
        Class::COUNTER => add(m.long >= 2.8, &["long"]),
        Class::FIREPLACE => add(m.long >= 1.5, &["large", "wide"]),
        Class::TV_MONITOR => add(m.long >= 1.3, &["large", "big", "wide"]),
        Class::WINDOW => {
            add(m.long >= 1.5, &["large", "wide", "big"]);
            add(m.long <= 0.8, &["small"]);
        }
        Class::SEATING => add(m.long >= 1.2, &["long"]),
        Class::MIRROR => add(m.height >= 1.2, &["tall", "long"]),
        _ => {}
    }
    out
}

/// Whether a person would name this class's colour (glass and mirrors have none to name).
fn colour_worth_saying(class: Class) -> bool {
    !matches!(
        class,
        Class::MIRROR | Class::WINDOW | Class::SHOWER | Class::BOARD_PANEL
    )
}

/// What `object`, standing in a room of type `room`, looks like; `solids` are the house's
/// solids of its instance. `None` for objects nobody names.
pub(super) fn look_of(object: &Object, room: RoomType, solids: &[&Solid]) -> Option<Look> {
    let m = Measure::of(&object.aabb);
    let names = names(object.class, room, m);
    if names.is_empty() {
        return None;
    }
    let colour = match colour_worth_saying(object.class).then(|| main_colour(object.class, solids))
    {
        Some(c) if c == LIGHT_GREY && object.class == Class::APPLIANCES => SILVER,
        Some(c) => c,
        None => &[],
    };
    Some(Look {
        class: object.class,
        names,
        colour,
        size: size_words(object.class, m),
        on_wall: matches!(
            object.class,
            Class::PICTURE | Class::MIRROR | Class::BOARD_PANEL
        ) || (object.class == Class::SHELVING && m.bottom > 1.2),
        overhead: object.class == Class::LIGHTING && m.bottom > 1.4,
    })
}

/// What a window looks like.
pub(super) fn look_of_window(window: &Window) -> Look {
    Look {
        class: Class::WINDOW,
        names: WINDOW,
        colour: &[],
        size: size_words(Class::WINDOW, Measure::of(&window.aabb)),
        on_wall: false,
        overhead: false,
    }
}

/// The colour of most of the object's own surface (parts of another class, a lamp's metal
/// pole on a fabric lamp, do not count): the name that at least 60% of the area has, if any.
fn main_colour(class: Class, solids: &[&Solid]) -> &'static [&'static str] {
    if class == Class::PICTURE {
        // A picture is seen by its canvas, the thin layer over its frame.
        return solids
            .iter()
            .filter(|s| s.class == class)
            .min_by(|a, b| thickness(a).total_cmp(&thickness(b)))
            .and_then(|s| colour_name(s.color))
            .unwrap_or(&[]);
    }
    let mut area_by_name: Vec<(&'static [&'static str], f32)> = Vec::new();
    let mut total = 0.0;
    for s in solids.iter().filter(|s| s.class == class) {
        let d = s.aabb.size();
        let area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
        total += area;
        if let Some(name) = colour_name(s.color) {
            match area_by_name.iter_mut().find(|(n, _)| *n == name) {
                Some((_, a)) => *a += area,
                None => area_by_name.push((name, area)),
            }
        }
    }
    area_by_name
        .into_iter()
        .find(|(_, a)| *a >= 0.6 * total && total > 0.0)
        .map_or(&[], |(n, _)| n)
}

fn thickness(s: &Solid) -> f32 {
    let d = s.aabb.size();
    d.x.min(d.y).min(d.z)
}

/// The colour of a bed's cover: its topmost layer when that covers at least half its
/// footprint (the blanket over the sheet).
pub(super) fn cover_colour(bed: &Object, solids: &[&Solid]) -> Option<&'static [&'static str]> {
    let s = bed.aabb.size();
    let top = solids
        .iter()
        .filter(|x| x.class == Class::BED && x.aabb.min.y > 0.4)
        .max_by(|a, b| a.aabb.max.y.total_cmp(&b.aabb.max.y))?;
    let t = top.aabb.size();
    (t.x * t.z >= 0.5 * s.x * s.z)
        .then(|| colour_name(top.color))
        .flatten()
}

/// The colour of a standing lamp's shade: its topmost solid.
pub(super) fn shade_colour(lamp: &Object, solids: &[&Solid]) -> Option<&'static [&'static str]> {
    let top = solids
        .iter()
        .filter(|x| x.class == Class::LIGHTING && x.aabb.max.y >= lamp.aabb.max.y - 0.01)
        .max_by(|a, b| a.aabb.size().x.total_cmp(&b.aabb.size().x))?;
    colour_name(top.color)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_words_follow_measurements() {
        let m = |long, short, height, bottom| Measure {
            long,
            short,
            height,
            bottom,
        };
        assert!(size_words(Class::BED, m(2.1, 1.6, 1.0, 0.0)).contains(&"double"));
        assert!(size_words(Class::BED, m(2.1, 1.2, 1.0, 0.0)).is_empty());
        assert!(size_words(Class::PLANT, m(0.5, 0.5, 1.4, 0.0)).contains(&"tall"));
    }
}
