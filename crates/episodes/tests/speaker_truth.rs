//! Instructions tell the truth about their paths: every room and landmark an instruction names
//! is along the route, in the order the instruction names them, and the last thing it names
//! stands where the route ends.
//!
//! The check reads only the house (its rooms, objects, windows and doorways), the route's
//! locations and the instruction's words, through a lexicon of its own; nothing of the
//! speaker's reasoning. A word names a room where the route stands in a room of that type, a
//! doorway where the route passes near one, and a thing where the route passes it (the route
//! location nearest it) or, for a thing beside the start or the stop, there; those points
//! must come in the instruction's order.

use glam::Vec3;
use sasra_episodes::speaker::describe_n;
use sasra_episodes::{generate_benchmark, sample_paths, Preset, SPLITS};
use sasra_nav::{NavConfig, NavGrid};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{Aabb, Class, House, Rng, RoomType, Scene};

/// How far from the route a named thing may stand (m): the speaker names landmarks within
/// 1.2 m and the things beside them or beside the goal, so 2 m leaves room for neither a
/// thing across the house nor one named out of turn far along the route.
const REACH_M: f32 = 2.0;
/// A thing is named where the route passes it: at the route location nearest it, or up to
/// this many locations (0.25 m each) after the thing named before it. Things said together
/// ("the picture above the bed", "the table with four chairs") are passed within this of
/// each other, whichever is named first.
const PASSING: usize = 6;
/// A thing this close to where the route starts or ends (m) may be named there, as the
/// things the agent faces at the start or stops beside are.
const AT_ENDS_M: f32 = 2.0;
/// How far outside a room the route may be when the room is named (m): the expert stops
/// within 0.5 m of a goal point that may lie by a doorway, so its last step can fall just
/// outside the goal's room.
const ROOM_SLACK_M: f32 = 0.5;

/// What a word of an instruction names.
#[derive(Clone, Copy, Debug, PartialEq)]
enum What {
    Room(RoomType),
    Thing(&'static [Class]),
    Window,
    Door,
}

/// The word at `words[i]` (with the one after it, for two-word room names), if it names a
/// room or a thing.
fn named(words: &[&str], i: usize) -> Option<What> {
    use Class as C;
    use What::*;
    let next = words.get(i + 1).copied().unwrap_or("");
    let room_pair = next == "room";
    Some(match words[i] {
        "living" | "family" | "sitting" if room_pair => Room(RoomType::LivingRoom),
        "dining" if room_pair || next == "area" => Room(RoomType::DiningRoom),
        "utility" if room_pair => Room(RoomType::Laundry),
        "laundry" => Room(RoomType::Laundry),
        "bedroom" => Room(RoomType::Bedroom),
        "bathroom" | "restroom" | "washroom" => Room(RoomType::Bathroom),
        "kitchen" | "kitchenette" => Room(RoomType::Kitchen),
        "hallway" | "hall" | "corridor" | "passageway" | "passage" | "walkway" => {
            Room(RoomType::Hallway)
        }
        "office" | "study" | "workroom" | "workspace" => Room(RoomType::Office),
        "lounge" | "den" | "parlor" => Room(RoomType::LivingRoom),
        "chair" | "chairs" | "armchair" | "armchairs" => Thing(&[C::CHAIR]),
        "seat" | "seats" => Thing(&[C::CHAIR, C::SOFA]),
        "table" | "tables" | "desk" | "desks" => Thing(&[C::TABLE]),
        "nightstand" | "dresser" | "dressers" | "drawers" | "bureau" => {
            Thing(&[C::CHEST_OF_DRAWERS])
        }
        "picture" | "pictures" | "painting" | "paintings" | "artwork" | "artworks" | "art"
        | "frame" | "frames" => Thing(&[C::PICTURE]),
        "cabinet" | "cabinets" | "cupboard" | "cupboards" | "wardrobe" | "armoire" | "vanity"
        | "buffet" | "credenza" | "console" | "entertainment" | "storage" => Thing(&[C::CABINET]),
        "couch" | "couches" | "sofa" | "sofas" | "loveseat" | "settee" => Thing(&[C::SOFA]),
        "bed" | "beds" => Thing(&[C::BED]),
        "plant" | "plants" | "houseplant" | "planter" | "planters" => Thing(&[C::PLANT]),
        "sink" | "sinks" | "basin" => Thing(&[C::SINK]),
        "toilet" => Thing(&[C::TOILET]),
        "stool" | "stools" => Thing(&[C::STOOL]),
        "towel" | "towels" => Thing(&[C::TOWEL]),
        "mirror" | "mirrors" => Thing(&[C::MIRROR]),
        "tv" | "television" | "televisions" | "computer" | "computers" | "screen" | "screens"
        | "pc" => Thing(&[C::TV_MONITOR]),
        "shower" | "showers" => Thing(&[C::SHOWER]),
        "bathtub" | "bathtubs" | "tub" | "tubs" | "bath" => Thing(&[C::BATHTUB]),
        "counter" | "counters" | "countertop" | "countertops" => Thing(&[C::COUNTER]),
        "fireplace" | "fireplaces" => Thing(&[C::FIREPLACE]),
        "bookshelf" | "bookshelves" | "bookcase" | "bookcases" | "shelf" | "shelves"
        | "shelving" => Thing(&[C::SHELVING]),
        "ottoman" | "ottomans" | "footstool" | "footrest" | "bench" | "benches" => {
            Thing(&[C::SEATING])
        }
        "equipment" => Thing(&[C::GYM_EQUIPMENT]),
        "machine" | "machines" => Thing(&[C::APPLIANCES, C::GYM_EQUIPMENT]),
        "fridge" | "refrigerator" | "stove" | "stoves" | "oven" | "ovens" | "microwave"
        | "microwaves" | "kettle" | "washer" | "cooker" => Thing(&[C::APPLIANCES]),
        "lamp" | "lamps" | "fixture" | "chandelier" => Thing(&[C::LIGHTING]),
        "pillow" | "pillows" | "cushion" | "cushions" => Thing(&[C::CUSHION]),
        "curtain" | "curtains" | "drapery" | "drapes" => Thing(&[C::CURTAIN]),
        "whiteboard" | "board" | "boards" => Thing(&[C::BOARD_PANEL]),
        "window" | "windows" => Window,
        "door" | "doors" | "doorway" | "doorways" | "opening" | "openings" | "entrance"
        | "entrances" | "entryway" | "entryways" | "entranceway" | "doorframe" | "threshold" => {
            Door
        }
        _ => return None,
    })
}

/// The rooms and things `text` names, in its order.
fn mentions(text: &str) -> Vec<(String, What)> {
    let lower = text.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_alphanumeric() && c != '-')
        .filter(|w| !w.is_empty())
        .collect();
    (0..words.len())
        .filter_map(|i| named(&words, i).map(|w| (words[i].to_owned(), w)))
        .collect()
}

fn floor_distance(aabb: &Aabb, p: Vec3) -> f32 {
    let dx = (aabb.min.x - p.x).max(p.x - aabb.max.x).max(0.0);
    let dz = (aabb.min.z - p.z).max(p.z - aabb.max.z).max(0.0);
    dx.hypot(dz)
}

/// The footprints of the things `what` names (objects of its classes, or windows).
fn things(house: &House, what: What) -> Vec<Aabb> {
    match what {
        What::Thing(classes) => house
            .objects
            .iter()
            .filter(|o| classes.contains(&o.class))
            .map(|o| o.aabb)
            .collect(),
        What::Window => house.windows.iter().map(|w| w.aabb).collect(),
        What::Room(_) | What::Door => Vec::new(),
    }
}

/// Where, at or after route location `at`, the route passes a thing `what` names: the
/// location nearest the thing (that within [`REACH_M`]), which may lie up to [`PASSING`]
/// locations before `at`; or the start or the end, for a thing beside them. Of several such
/// things, the earliest.
fn passes(house: &House, what: What, locations: &[Vec3], at: usize) -> Option<usize> {
    let last = locations.len() - 1;
    let mut best: Option<usize> = None;
    for aabb in things(house, what) {
        let (nearest, d) = locations
            .iter()
            .enumerate()
            .map(|(i, p)| (i, floor_distance(&aabb, *p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        let mut here = Vec::new();
        if d < REACH_M && nearest + PASSING >= at {
            here.push(nearest.max(at));
        }
        if at <= PASSING && floor_distance(&aabb, locations[0]) < AT_ENDS_M {
            here.push(at);
        }
        if floor_distance(&aabb, locations[last]) < AT_ENDS_M {
            here.push(last);
        }
        if let Some(h) = here.into_iter().min() {
            best = Some(best.map_or(h, |b| b.min(h)));
        }
    }
    best
}

/// Whether `what` is true of the route at `p`.
fn holds(house: &House, what: What, p: Vec3) -> bool {
    match what {
        What::Room(t) => house.rooms.iter().any(|r| {
            let q = &r.rect;
            r.room_type == t
                && p.x >= q.x0 - ROOM_SLACK_M
                && p.x <= q.x1 + ROOM_SLACK_M
                && p.z >= q.z0 - ROOM_SLACK_M
                && p.z <= q.z1 + ROOM_SLACK_M
        }),
        What::Thing(classes) => house
            .objects
            .iter()
            .any(|o| classes.contains(&o.class) && floor_distance(&o.aabb, p) < REACH_M),
        What::Window => house
            .windows
            .iter()
            .any(|w| floor_distance(&w.aabb, p) < REACH_M),
        What::Door => house
            .doors
            .iter()
            .any(|d| Vec3::new(d.center.x - p.x, 0.0, d.center.z - p.z).length() < REACH_M),
    }
}

/// Checks `text` against the route `locations` through `house`; the error says which word
/// has no place on the route after the ones before it.
fn check(house: &House, locations: &[Vec3], text: &str) -> Result<(), String> {
    let said = mentions(text);
    let Some(end) = locations.last() else {
        return Err("an empty route".into());
    };
    let mut at = 0;
    for (word, what) in &said {
        let found = match what {
            What::Thing(_) | What::Window => passes(house, *what, locations, at),
            What::Room(_) | What::Door => {
                (at..locations.len()).find(|&i| holds(house, *what, locations[i]))
            }
        };
        match found {
            Some(i) => at = i,
            None => {
                return Err(format!(
                    "{word:?} is not along the route after location {at} of {}",
                    locations.len()
                ))
            }
        }
    }
    match said.iter().rev().find(|(_, w)| matches!(w, What::Thing(_))) {
        Some((word, what)) if !holds(house, *what, *end) => Err(format!(
            "{word:?}, the last thing named, is not where the route ends"
        )),
        Some(_) => Ok(()),
        None => Err("names nothing to stop by".into()),
    }
}

fn assert_all_true(cases: &[(String, Result<(), String>)], least: usize) {
    assert!(cases.len() >= least, "only {} instructions", cases.len());
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|(text, r)| r.as_ref().err().map(|e| format!("{e}: {text}")))
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} instructions are untrue, e.g.\n{}",
        wrong.len(),
        cases.len(),
        wrong[..wrong.len().min(5)].join("\n")
    );
}

/// The tiny benchmark as written: its houses, routes and instructions read back from the
/// files.
#[test]
fn the_tiny_benchmarks_instructions_name_what_is_along_their_routes_in_order() {
    let dir = tempfile::tempdir().unwrap();
    generate_benchmark(&Preset::Tiny.config(), 3, dir.path(), &|_, _, _| {}).unwrap();
    let mut cases = Vec::new();
    for split in SPLITS {
        let d = dir.path().join(split);
        let dataset = sasra_data::read_dataset(&d.join(format!("{split}.json.gz"))).unwrap();
        let gt = sasra_data::read_ground_truth(&d.join(format!("{split}_gt.json.gz"))).unwrap();
        for e in &dataset.episodes {
            let scene = Scene::load(&dir.path().join("scenes").join(&e.scene_id)).unwrap();
            let house = scene.house.unwrap();
            let locations: Vec<Vec3> = gt[&e.episode_id]
                .locations
                .iter()
                .map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
                .collect();
            let text = &e.instruction.instruction_text;
            cases.push((text.clone(), check(&house, &locations, text)));
        }
    }
    assert_all_true(&cases, 60);
}

/// More houses and more instructions per path than the tiny preset holds.
#[test]
fn instructions_over_many_houses_name_what_is_along_their_routes_in_order() {
    let cfg = Preset::Tiny.config();
    let gen = GenConfig {
        min_rooms: 5,
        max_rooms: 9,
        ..GenConfig::default()
    };
    let mut cases = Vec::new();
    for seed in 20..50 {
        let house = generate(seed, &gen);
        let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
        let mut rng = Rng::new(seed);
        for path in sample_paths(&house, &grid, &cfg, 8, &mut rng).unwrap() {
            for text in describe_n(&house, &path, 6, &mut rng) {
                let r = check(&house, &path.locations, &text);
                cases.push((text, r));
            }
        }
    }
    assert_all_true(&cases, 30 * 8 * 6);
}

/// The check can fail: the same instruction against another route, or its landmarks in the
/// reverse order, is caught.
#[test]
fn the_check_catches_a_route_out_of_order() {
    let gen = GenConfig {
        min_rooms: 5,
        max_rooms: 9,
        ..GenConfig::default()
    };
    let house = generate(21, &gen);
    let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
    let mut rng = Rng::new(21);
    let paths = sample_paths(&house, &grid, &Preset::Tiny.config(), 8, &mut rng).unwrap();
    let mut caught = 0;
    for path in &paths {
        let text = describe_n(&house, path, 1, &mut rng).remove(0);
        assert_eq!(check(&house, &path.locations, &text), Ok(()), "{text}");
        let mut backwards = path.locations.clone();
        backwards.reverse();
        caught += usize::from(check(&house, &backwards, &text).is_err());
    }
    assert!(
        caught * 2 >= paths.len(),
        "{caught} of {} caught",
        paths.len()
    );
}

/// Every name the speaker may give a thing holds a word this check reads, so none of the
/// things it names escapes the check.
#[test]
fn every_name_the_speaker_uses_is_read() {
    for name in sasra_episodes::speaker::thing_names() {
        let read = mentions(name);
        assert!(
            read.iter()
                .any(|(_, w)| matches!(w, What::Thing(_) | What::Window)),
            "{name:?} names no thing this check knows"
        );
    }
}

#[test]
fn mentions_are_read_in_order_with_two_word_rooms() {
    let m = mentions(
        "Leave the living room, pass the sofa sitting in the corner and stop by the sink.",
    );
    let words: Vec<&str> = m.iter().map(|(w, _)| w.as_str()).collect();
    assert_eq!(words, ["living", "sofa", "sink"]);
    assert_eq!(m[0].1, What::Room(RoomType::LivingRoom));
}
