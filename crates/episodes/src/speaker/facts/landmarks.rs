//! The landmarks a route passes, and what can be said of each: its side, its place in the
//! room, and what stands on, above or around it.

use super::geom::{closest_pass, floor_distance, gap_2d, passed_at, side_at, wall_gaps, Side};
use super::route::leg_of;
use super::{Event, Held, Landmark, Leg, Relation, Scene, Spot};
use crate::speaker::look::{cover_colour, look_of_window, shade_colour, Look};
use crate::PathSample;
use sasra_scene::{Aabb, Class, House, Object};

/// Objects closer than this to the route (m) are landmarks it passes.
pub(super) const LANDMARK_M: f32 = 1.2;
/// Things said of a landmark (what it stands on, what is around it) are said only when they
/// too are this close (m) to where the route passes it...
pub(super) const RELATED_M: f32 = 1.6;
/// ...and the route passes them there too, within this many locations, so naming them
/// with it never puts them out of route order.
pub(super) const SAME_PLACE: usize = 4;
/// A lamp overhead is walked under when the route passes this close (m) to its footprint.
const UNDER_M: f32 = 0.3;
/// Landmarks this close together (route locations) and alike are counted as one ("two
/// pictures").
const ALIKE_WITHIN: usize = 12;

/// Classes named only as part of something else: pillows on a couch, curtains at a window.
pub(super) fn only_as_part(class: Class) -> bool {
    matches!(class, Class::CUSHION | Class::CURTAIN)
}

/// Adds to each leg the landmarks passed in its room, in route order.
pub(super) fn add(scene: &Scene, path: &PathSample, legs: &mut [Leg]) {
    let house = scene.house;
    // Another object of the goal's class would make the goal ambiguous ("past the picture
    // ... stop by the painting").
    let goal_class = house.object(path.goal_object).map(|o| o.class);
    let mut passed: Vec<(Landmark, usize, Class)> = Vec::new();
    for (o, look) in &scene.named {
        if Some(o.class) == goal_class || only_as_part(o.class) || seated_at_table(scene, o) {
            continue;
        }
        // A lamp overhead is passed only by walking under it.
        let reach = if look.overhead { UNDER_M } else { LANDMARK_M };
        if let Some(i) = closest_pass(&path.locations, &o.aabb, reach) {
            let mut l = landmark(path, i, &o.aabb, look.clone());
            let here = |a: &Aabb| passed_here(path, i, a);
            l.spot = spot(house, o.room, &o.aabb, look, &here);
            l.rel = relation(scene, o, &here);
            passed.push((l, o.room, o.class));
        }
    }
    for w in &house.windows {
        if let Some(i) = closest_pass(&path.locations, &w.aabb, LANDMARK_M) {
            let mut l = landmark(path, i, &w.aabb, look_of_window(w));
            l.rel = curtains(scene, &w.aabb, &|a: &Aabb| passed_here(path, i, a));
            passed.push((l, w.room, Class::WINDOW));
        }
    }
    passed.sort_by_key(|(l, _, _)| (l.index, l.look.names[0].one));
    for (l, room, class) in passed {
        let k = leg_of(legs, l.index);
        // Named in the leg of the room it stands in, not where it is glimpsed through a
        // doorway.
        if legs[k].room_id == room {
            legs[k].pictures += usize::from(class == Class::PICTURE);
            push_alike(&mut legs[k].events, l);
        }
    }
}

/// Whether a thing beside the landmark passed at route location `i` is passed there too:
/// within [`RELATED_M`] of that location and nearest the route within [`SAME_PLACE`] of it.
fn passed_here(path: &PathSample, i: usize, a: &Aabb) -> bool {
    floor_distance(a, path.locations[i]) < RELATED_M && passed_at(&path.locations, a, i, SAME_PLACE)
}

fn landmark(path: &PathSample, i: usize, aabb: &Aabb, look: Look) -> Landmark {
    // Ahead two metres before the route reaches it, and some way off.
    let before = i.saturating_sub(8);
    let toward = i - before >= 6 && side_at(path, before, aabb) == Some(Side::Ahead);
    Landmark {
        side: side_at(path, i, aabb).filter(|s| s.is_lateral()),
        look,
        count: 1,
        index: i,
        spot: None,
        rel: None,
        toward,
    }
}

/// Adds `l` to the leg, or counts it in the landmark before when that is one alike beside it
/// ("two pictures").
fn push_alike(events: &mut Vec<Event>, l: Landmark) {
    if let Some(Event::Pass(prev)) = events.last_mut() {
        let alike = prev.look.names == l.look.names
            && prev.look.colour == l.look.colour
            && !prev.look.names[0].many.is_empty()
            && prev.rel.is_none()
            && l.rel.is_none();
        if alike && l.index - prev.index <= ALIKE_WITHIN {
            prev.count += 1;
            if prev.side != l.side {
                prev.side = None;
            }
            prev.look.size.retain(|w| l.look.size.contains(w));
            prev.spot = None;
            prev.toward = false;
            return;
        }
    }
    events.push(Event::Pass(l));
}

/// Where in its room a box stands: in a corner (against two walls), in the middle (far from
/// all), by a window of the room for which `seen` holds, or against one wall.
pub(super) fn spot(
    house: &House,
    room: usize,
    aabb: &Aabb,
    look: &Look,
    seen: &dyn Fn(&Aabb) -> bool,
) -> Option<Spot> {
    let r = &house.rooms.get(room)?.rect;
    let gaps = wall_gaps(r, aabb);
    let near = |g: f32| g < 0.3;
    let on_x = near(gaps[0]) || near(gaps[1]);
    let on_z = near(gaps[2]) || near(gaps[3]);
    if on_x && on_z && !look.on_wall {
        return Some(Spot::Corner);
    }
    if gaps.iter().all(|g| *g > 0.9) {
        return Some(Spot::Middle);
    }
    let by_window = house
        .windows
        .iter()
        .any(|w| w.room == room && gap_2d(&w.aabb, aabb) < 0.4 && seen(&w.aabb));
    if by_window {
        return Some(Spot::ByWindow);
    }
    let against =
        gaps.iter().filter(|g| **g < 0.1).count() == 1 && !look.on_wall && aabb.min.y < 0.05;
    against.then_some(Spot::AgainstWall)
}

/// Whether `o` is a chair at a table (said as "the table with four chairs").
fn seated_at_table(scene: &Scene, o: &Object) -> bool {
    o.class == Class::CHAIR
        && scene
            .named
            .iter()
            .any(|(t, _)| t.class == Class::TABLE && gap_2d(&t.aabb, &o.aabb) < 0.35)
}

/// Whether `x`'s footprint holds `o`'s centre, widened by `pad`.
fn holds_centre(x: &Aabb, o: &Aabb, pad: f32) -> bool {
    let c = o.center();
    c.x >= x.min.x - pad && c.x <= x.max.x + pad && c.z >= x.min.z - pad && c.z <= x.max.z + pad
}

/// What `o` stands on, hangs above, has around or on it, of the things for which `here`
/// holds (passed where `o` is).
pub(super) fn relation(
    scene: &Scene,
    o: &Object,
    here: &dyn Fn(&Aabb) -> bool,
) -> Option<Relation> {
    let near = |x: &Object| x.instance != o.instance && x.room == o.room && here(&x.aabb);
    let named = || scene.named.iter().filter(move |(x, _)| near(x));
    let on_top_of =
        |x: &Aabb, y: &Aabb| (x.max.y - y.min.y).abs() < 0.05 && holds_centre(x, y, 0.0);
    if let Some((_, l)) =
        named().find(|(x, _)| !only_as_part(x.class) && on_top_of(&x.aabb, &o.aabb))
    {
        return Some(Relation::On(l.clone()));
    }
    if let Some(r) = around(scene, o, &near) {
        return Some(r);
    }
    if let Some(held) = held(scene.house, o, &near) {
        return Some(Relation::Holding(held));
    }
    let on_wall = scene.look(o.instance).is_some_and(|l| l.on_wall);
    let above = |x: &Object, y: &Object| {
        y.aabb.min.y > x.aabb.max.y + 0.1 && holds_centre(&x.aabb, &y.aabb, 0.35)
    };
    if on_wall {
        if let Some((_, l)) = named().find(|(x, _)| !only_as_part(x.class) && above(x, o)) {
            return Some(Relation::Above(l.clone()));
        }
    }
    if let Some((_, l)) = named().find(|(x, l)| l.on_wall && above(o, x)) {
        return Some(Relation::Below(l.clone()));
    }
    named()
        .find(|(x, l)| {
            !only_as_part(x.class)
                && !l.on_wall
                && x.class != o.class
                && gap_2d(&x.aabb, &o.aabb) < 0.25
                && x.aabb.min.y < 0.05
                && o.aabb.min.y < 0.05
        })
        .map(|(_, l)| Relation::Beside(l.clone()))
}

/// Chairs at a table, pillows on a couch or bed, nightstands either side of a bed.
fn around(scene: &Scene, o: &Object, near: &dyn Fn(&Object) -> bool) -> Option<Relation> {
    let of = |class: Class, keep: &dyn Fn(&Object) -> bool| -> Vec<(&Object, &Look)> {
        scene
            .named
            .iter()
            .filter(|(x, _)| x.class == class && near(x) && keep(x))
            .map(|(x, l)| (*x, l))
            .collect()
    };
    let with = |v: Vec<(&Object, &Look)>| {
        v.first()
            .map(|(_, l)| Relation::With((*l).clone(), v.len()))
    };
    match o.class {
        Class::TABLE => with(of(Class::CHAIR, &|x| gap_2d(&x.aabb, &o.aabb) < 0.35)),
        Class::BED => {
            let stands = of(Class::CHEST_OF_DRAWERS, &|x| {
                gap_2d(&x.aabb, &o.aabb) < 0.15
            });
            let opposite = stands.len() == 2 && {
                let (a, b) = (stands[0].0.aabb.center(), stands[1].0.aabb.center());
                let c = o.aabb.center();
                (a - c).dot(b - c) < 0.0
            };
            if opposite && stands[0].1.names == stands[1].1.names {
                return Some(Relation::Flanked(stands[0].1.clone()));
            }
            if let Some(c) = cover_colour(o, scene.solids_of(o.instance)) {
                return Some(Relation::Covered(c));
            }
            with(of(Class::CUSHION, &|x| o.aabb.contains(x.aabb.center())))
        }
        Class::SOFA => with(of(Class::CUSHION, &|x| o.aabb.contains(x.aabb.center()))),
        Class::LIGHTING if o.aabb.min.y < 1.4 => {
            shade_colour(o, scene.solids_of(o.instance)).map(Relation::Shaded)
        }
        _ => None,
    }
}

/// Small unnamed things on a piece of furniture: books on a bookshelf, clothes on a washing
/// machine, trinkets on a table or a dresser.
fn held(house: &House, o: &Object, near: &dyn Fn(&Object) -> bool) -> Option<Held> {
    let small = |x: &Object| matches!(x.class, Class::OBJECTS | Class::CLOTHES) && near(x);
    let inside = |x: &Object| {
        o.aabb.contains(x.aabb.center())
            || ((o.aabb.max.y - x.aabb.min.y).abs() < 0.05 && holds_centre(&o.aabb, &x.aabb, 0.0))
    };
    let mut things = house.objects.iter().filter(|x| small(x) && inside(x));
    let first = things.next()?;
    Some(match (o.class, first.class) {
        (Class::SHELVING, Class::OBJECTS) if o.aabb.min.y < 0.05 => Held::Books,
        (_, Class::CLOTHES) => Held::Clothes,
        (Class::TABLE | Class::CHEST_OF_DRAWERS | Class::CABINET | Class::COUNTER, _) => {
            Held::Items
        }
        _ => return None,
    })
}

/// The curtains beside a window for which `here` holds, said as "the window with the blue
/// curtains".
fn curtains(scene: &Scene, window: &Aabb, here: &dyn Fn(&Aabb) -> bool) -> Option<Relation> {
    let beside: Vec<&Look> = scene
        .named
        .iter()
        .filter(|(x, _)| x.class == Class::CURTAIN && gap_2d(&x.aabb, window) < 0.5)
        .filter(|(x, _)| here(&x.aabb))
        .map(|(_, l)| l)
        .collect();
    beside
        .first()
        .map(|l| Relation::With((*l).clone(), beside.len()))
}
