//! The speaker's left and right: every turn an instruction says is to the left or the right is
//! a turn of the route that way, and everything it says is on the agent's left or right is on
//! that side of the agent where the route passes it.
//!
//! The sign convention is Habitat's: y is up, the agent looks along its -z, and TURN_LEFT
//! turns it by +turn_angle about +y (`rotation * Quat::from_rotation_y(+angle)` in
//! `sasra_nav::apply`): counter-clockwise seen from above, so facing -z its left is -x. A
//! heading change from `a` to `b` is a left turn when `(a × b).y > 0`, and a point `q` is on
//! the left of an agent at `p` facing `h` when `(h × (q - p)).y > 0`. The test does not take
//! the convention on trust: it integrates the expert's own actions from the episode's start
//! rotation (TURN_LEFT as +15° about +y) and checks that every whole forward step moves the
//! agent the way it then faces (within [`STEP_OFF_MAX_DEG`]; the wrong sign would put a step
//! after any turn 30° or more off), and that TURN_LEFT applied by the simulator takes -z to -x.
//!
//! The check reads the house, the episode's start rotation, reference path, ground-truth
//! locations and actions, and the instruction's words through a lexicon of its own; nothing of
//! the speaker's reasoning (its facts are private to the crate). Sides are judged from where
//! the agent faces, from the actions; turns from the reference path's vertices. Every use of
//! "left" or "right" in an instruction must be read as a turn, a side, or the adverb ("right
//! next to"), so a new phrasing cannot slip past unchecked.
//!
//! The check can fail: each instruction is also checked with its turns, and then its sides,
//! read the other way round, as a speaker with a sign backwards would write them (a flipped
//! `heading_change_deg`, `Side::of` or `Turn::from_deg`, or `ON_LEFT` and `ON_RIGHT` swapped),
//! and most of them must be caught. Some cannot be: a flipped side is still true where
//! another thing of the class stands across the route.

use glam::{Quat, Vec3};
use sasra_episodes::speaker::describe_n;
use sasra_episodes::{generate_benchmark, sample_paths, Preset, SPLITS};
use sasra_nav::{apply, Action, MotionConfig, NavConfig, NavGrid};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{Aabb, Class, House, Pose, Rng, Scene};

/// The expert's turn per TURN_LEFT or TURN_RIGHT (degrees).
const TURN_DEG: f32 = 15.0;
/// Heading changes of the reference path smaller than this (degrees) are no turn: the speaker
/// says none under 35.
const TURN_MIN_DEG: f32 = 30.0;
/// ...and larger than this a turn around, said without a side.
const TURN_MAX_DEG: f32 = 155.0;
/// How far off the agent's facing a whole forward step may go (degrees).
const STEP_OFF_MAX_DEG: f32 = 20.0;
/// How far from the route a thing said to be on one side may stand (m); the speaker names
/// landmarks within 1.2 m and things beside the stop within 1 m.
const REACH_M: f32 = 2.0;
/// A side must be at least this far off straight ahead or behind (degrees) to count: the
/// speaker calls a thing lateral from 35 degrees off.
const LATERAL_MIN_DEG: f32 = 10.0;
/// What an instruction says comes in route order, give or take this many locations (0.25 m
/// each): "turn left after the couch" names the turn first.
const ORDER_SLACK: usize = 8;
/// A doorway's side is judged as the route approaches it: at the route locations up to this
/// many (0.25 m each) before the one nearest its centre.
const DOOR_APPROACH: usize = 12;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Hand {
    Left,
    Right,
}

impl Hand {
    fn other(self) -> Hand {
        match self {
            Hand::Left => Hand::Right,
            Hand::Right => Hand::Left,
        }
    }
}

/// What a side phrase puts on that side.
#[derive(Clone, Debug, PartialEq)]
enum Referent {
    Things(Vec<Class>),
    Window,
    /// A doorway, or "the room on your left" (the doorway into it).
    Door,
}

/// A left or a right an instruction says, in its order.
#[derive(Clone, Debug, PartialEq)]
enum Said {
    /// Turn that way, `times` in a row ("turn left twice").
    Turn { hand: Hand, times: usize },
    /// `what` (named by `word`) is on that side.
    Side {
        hand: Hand,
        what: Referent,
        word: String,
    },
}

/// The route as the files hold it.
struct Route {
    start_rotation: Quat,
    locations: Vec<Vec3>,
    actions: Vec<Action>,
    reference: Vec<Vec3>,
}

/// The floor-plane angle from `a` to `b` (degrees, left positive: `(a × b).y > 0`).
fn signed_deg(a: Vec3, b: Vec3) -> f32 {
    let (a, b) = (Vec3::new(a.x, 0.0, a.z), Vec3::new(b.x, 0.0, b.z));
    a.cross(b).y.atan2(a.dot(b)).to_degrees()
}

/// The floor direction an agent of yaw `deg` faces: -z turned `deg` about +y.
fn facing(deg: f32) -> Vec3 {
    Quat::from_rotation_y(deg.to_radians()) * Vec3::NEG_Z
}

fn hand_of(deg: f32) -> Hand {
    if deg > 0.0 {
        Hand::Left
    } else {
        Hand::Right
    }
}

/// Where the agent faces at each route location: as it arrived there (the yaw of the step
/// that reached it; the start rotation at the start) and as it left (the yaw of the next
/// step; the final yaw at the end). Checks on the way that each full forward step goes where
/// the agent faces.
fn yaws(route: &Route) -> Result<Vec<(f32, f32)>, String> {
    let f = route.start_rotation * Vec3::NEG_Z;
    let mut yaw = (-f.x).atan2(-f.z).to_degrees();
    let locs = &route.locations;
    let steps = route
        .actions
        .iter()
        .filter(|a| **a == Action::MoveForward)
        .count();
    if steps + 1 != locs.len() {
        return Err(format!("{steps} forward steps to {} locations", locs.len()));
    }
    let mut out = vec![(yaw, yaw); locs.len()];
    let mut at = 0;
    for a in &route.actions {
        match a {
            Action::TurnLeft => yaw += TURN_DEG,
            Action::TurnRight => yaw -= TURN_DEG,
            Action::MoveForward => {
                let step = locs[at + 1] - locs[at];
                let off = signed_deg(facing(yaw), step).abs();
                // A step cut short or slid along a wall goes elsewhere, and one snapped onto
                // the navigable cells up to a dozen degrees off; a whole one never as far as the
                // 30 degrees (twice a turn) that a turn taken the other way would put it.
                if (step.length() - 0.25).abs() < 1e-3 && off > STEP_OFF_MAX_DEG {
                    return Err(format!(
                        "step {at} goes {off} degrees off the agent's facing"
                    ));
                }
                out[at].1 = yaw;
                at += 1;
                out[at].0 = yaw;
            }
            Action::Stop => {}
        }
    }
    out[at].1 = yaw;
    Ok(out)
}

/// The route's turns in order, by side, each at the route location nearest where it turns:
/// from the start heading onto the first reference segment (at the start), then at each
/// reference vertex.
fn route_turns(route: &Route) -> Vec<(usize, Hand)> {
    let r = &route.reference;
    let mut changes = Vec::new();
    if r.len() >= 2 {
        changes.push((
            0,
            signed_deg(route.start_rotation * Vec3::NEG_Z, r[1] - r[0]),
        ));
    }
    for i in 1..r.len().saturating_sub(1) {
        let at = nearest_point(&route.locations, r[i]);
        changes.push((at, signed_deg(r[i] - r[i - 1], r[i + 1] - r[i])));
    }
    changes
        .into_iter()
        .filter(|(_, d)| (TURN_MIN_DEG..=TURN_MAX_DEG).contains(&d.abs()))
        .map(|(at, d)| (at, hand_of(d)))
        .collect()
}

fn nearest_point(locs: &[Vec3], p: Vec3) -> usize {
    (0..locs.len())
        .min_by(|&a, &b| locs[a].distance(p).total_cmp(&locs[b].distance(p)))
        .unwrap_or(0)
}

/// Whether `q` is on `hand`'s side of an agent at `p` facing either way of `yaw`.
fn on_side(p: Vec3, yaw: (f32, f32), q: Vec3, hand: Hand) -> bool {
    let to = q - p;
    if to.x.hypot(to.z) < 0.05 {
        return false;
    }
    [yaw.0, yaw.1].into_iter().any(|y| {
        let d = signed_deg(facing(y), to);
        hand_of(d) == hand && (LATERAL_MIN_DEG..=180.0 - LATERAL_MIN_DEG).contains(&d.abs())
    })
}

fn nearest_on(aabb: &Aabb, p: Vec3) -> Vec3 {
    Vec3::new(
        p.x.clamp(aabb.min.x, aabb.max.x),
        p.y,
        p.z.clamp(aabb.min.z, aabb.max.z),
    )
}

fn floor_distance(aabb: &Aabb, p: Vec3) -> f32 {
    let q = nearest_on(aabb, p);
    (q.x - p.x).hypot(q.z - p.z)
}

/// The route locations where one of the boxes is on `hand`'s side: where the route passes it
/// nearest (within [`REACH_M`]), or at the stop for one within reach of it
/// (the things said beside the goal).
fn boxes_on_side(boxes: &[Aabb], route: &Route, yaws: &[(f32, f32)], hand: Hand) -> Vec<usize> {
    let locs = &route.locations;
    let last = locs.len() - 1;
    let mut out = Vec::new();
    for b in boxes {
        let near = |i: &usize| floor_distance(b, locs[*i]) < REACH_M;
        let nearest = (0..locs.len())
            .min_by(|&x, &y| floor_distance(b, locs[x]).total_cmp(&floor_distance(b, locs[y])));
        for i in nearest.into_iter().chain([last]).filter(near) {
            if on_side(locs[i], yaws[i], nearest_on(b, locs[i]), hand) {
                out.push(i);
            }
        }
    }
    out
}

/// The route locations nearest the doorways within [`REACH_M`] of the route that are on
/// `hand`'s side as the route approaches them.
fn doors_on_side(house: &House, route: &Route, yaws: &[(f32, f32)], hand: Hand) -> Vec<usize> {
    let locs = &route.locations;
    let mut out = Vec::new();
    for d in &house.doors {
        let flat = |i: usize| (locs[i].x - d.center.x).hypot(locs[i].z - d.center.z);
        let n = (0..locs.len())
            .min_by(|&a, &b| flat(a).total_cmp(&flat(b)))
            .unwrap_or(0);
        let seen = (n.saturating_sub(DOOR_APPROACH)..=n)
            .any(|i| flat(i) > 0.3 && on_side(locs[i], yaws[i], d.center, hand));
        if flat(n) < REACH_M && seen {
            out.push(n);
        }
    }
    out
}

/// Checks every left and right `text` says against `route` through `house`, in route order:
/// each turn said is one of the route's turns that way after the turn said before, and each
/// thing said to be on a side is on it where the route passes it, none more than
/// [`ORDER_SLACK`] locations before the thing said before it. `flip` reads the turns, the sides,
/// or both the other way round (as a speaker with its sign backwards would write them).
/// Returns how many lefts and rights were checked.
fn check(house: &House, route: &Route, text: &str, flip: (bool, bool)) -> Result<usize, String> {
    let said = read_sides(text)?;
    let yaws = yaws(route)?;
    let turns = route_turns(route);
    let (mut at, mut next_turn) = (0, 0);
    for s in &said {
        match s {
            Said::Turn { hand, times } => {
                let hand = if flip.0 { hand.other() } else { *hand };
                for _ in 0..*times {
                    let k = (next_turn..turns.len())
                        .find(|&k| turns[k].1 == hand && turns[k].0 + ORDER_SLACK >= at)
                        .ok_or_else(|| {
                            format!("no {hand:?} turn on the route after location {at}")
                        })?;
                    (at, next_turn) = (at.max(turns[k].0), k + 1);
                }
            }
            Said::Side { hand, what, word } => {
                let hand = if flip.1 { hand.other() } else { *hand };
                let found = match what {
                    Referent::Things(classes) => {
                        let boxes: Vec<Aabb> = house
                            .objects
                            .iter()
                            .filter(|o| classes.contains(&o.class))
                            .map(|o| o.aabb)
                            .collect();
                        boxes_on_side(&boxes, route, &yaws, hand)
                    }
                    Referent::Window => {
                        let boxes: Vec<Aabb> = house.windows.iter().map(|w| w.aabb).collect();
                        boxes_on_side(&boxes, route, &yaws, hand)
                    }
                    Referent::Door => doors_on_side(house, route, &yaws, hand),
                };
                let i = found
                    .into_iter()
                    .filter(|i| i + ORDER_SLACK >= at)
                    .min()
                    .ok_or_else(|| {
                        format!("no {word:?} on the {hand:?} along the route after location {at}")
                    })?;
                at = at.max(i);
            }
        }
    }
    Ok(said.len())
}

/// Words a turn is made with ("turn", "make a left", "bear right").
const TURN_VERBS: &[&str] = &[
    "turn", "make", "take", "go", "hang", "head", "rotate", "pivot", "bear", "veer", "curve",
    "angle",
];
/// Words between a turn's verb and its side ("make a sharp left", "turn 90 degrees to the
/// left").
const TURN_FILLERS: &[&str] = &[
    "a",
    "an",
    "the",
    "to",
    "your",
    "towards",
    "slightly",
    "sharply",
    "very",
    "hard",
    "sharp",
    "slight",
    "quick",
    "little",
    "bit",
    "immediate",
    "exactly",
    "90",
    "ninety",
    "45",
    "forty",
    "five",
    "135",
    "degrees",
];
/// Words after "right" that make it an adverb ("right next to", "right away").
const RIGHT_ADVERB: &[&str] = &["next", "in", "away", "when", "up", "behind", "beside"];
/// Words that end a clause for the search of what a side phrase is about.
const CLAUSE_ENDS: &[&str] = &[",", ".", ";", "and", "then"];

/// The words of `text` in lower case, with each `,` `.` `;` a word of its own.
fn words(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut w = String::new();
    for c in text.to_lowercase().chars() {
        if c.is_alphanumeric() || c == '\'' {
            w.push(c);
            continue;
        }
        if !w.is_empty() {
            out.push(std::mem::take(&mut w));
        }
        if matches!(c, ',' | '.' | ';') {
            out.push(c.to_string());
        }
    }
    if !w.is_empty() {
        out.push(w);
    }
    out
}

/// The lefts and rights `text` says, in order; an error for a "left" or "right" it cannot
/// read, or a side phrase about nothing it knows.
fn read_sides(text: &str) -> Result<Vec<Said>, String> {
    let w = words(text);
    let at = |i: usize| w.get(i).map_or("", String::as_str);
    let mut out = Vec::new();
    for j in 0..w.len() {
        let hand = match at(j) {
            "left" => Hand::Left,
            "right" | "clockwise" => Hand::Right,
            "nine" | "9" if at(j + 1) == "o'clock" => {
                out.push(side_phrase(&w, j, j + 2, Hand::Left)?);
                continue;
            }
            "three" | "3" if at(j + 1) == "o'clock" => {
                out.push(side_phrase(&w, j, j + 2, Hand::Right)?);
                continue;
            }
            _ => continue,
        };
        let mut k = j;
        while k > 0 && TURN_FILLERS.contains(&at(k - 1)) {
            k -= 1;
        }
        if k > 0 && TURN_VERBS.contains(&at(k - 1)) {
            let end = (j..w.len())
                .find(|&i| CLAUSE_ENDS.contains(&at(i)))
                .unwrap_or(w.len());
            let times = if w[j..end].iter().any(|x| x == "twice") {
                2
            } else {
                1
            };
            out.push(Said::Turn { hand, times });
        } else if j >= 2 && matches!(at(j - 1), "your" | "the") && matches!(at(j - 2), "on" | "to")
        {
            out.push(side_phrase(&w, j - 2, j + 1, hand)?);
        } else if hand == Hand::Right && RIGHT_ADVERB.contains(&at(j + 1)) {
            // "right next to", "right away": no side.
        } else {
            return Err(format!("an unread {:?} at word {j}", at(j)));
        }
    }
    Ok(out)
}

/// What the side phrase `w[start..end]` is about: the first thing named in its clause before
/// it ("pass the couch with the red pillows on your left": the couch), or, where nothing is
/// ("looking to your left, you will see a plant"), the first in the clause after it.
fn side_phrase(w: &[String], start: usize, end: usize, hand: Hand) -> Result<Said, String> {
    let ends = |x: &String| CLAUSE_ENDS.contains(&x.as_str());
    let from = w[..start].iter().rposition(ends).map_or(0, |i| i + 1);
    let after = w[end..]
        .iter()
        .position(ends)
        .map_or(w.len(), |i| end + i + 1);
    let until = w[after..]
        .iter()
        .position(ends)
        .map_or(w.len(), |i| after + i);
    let found = first_named(w, from, start).or_else(|| first_named(w, after, until));
    match found {
        Some((word, what)) => Ok(Said::Side { hand, what, word }),
        None => Err(format!(
            "{:?} is about nothing named",
            w[from..end].join(" ")
        )),
    }
}

/// The first thing, window or doorway named in `w[from..to]`, with the words of a compound
/// name read together ("tv stand": a tv or a cabinet).
fn first_named(w: &[String], from: usize, to: usize) -> Option<(String, Referent)> {
    let i = (from..to).find(|&i| referent(w, i).is_some())?;
    let mut what = referent(w, i)?;
    let mut k = i + 1;
    while let (Referent::Things(classes), Some(Referent::Things(more))) =
        (&mut what, (k < to).then(|| referent(w, k)).flatten())
    {
        classes.extend(more);
        k += 1;
    }
    Some((w[i..k].join(" "), what))
}

/// What word `w[i]` names, if a thing, a window or a doorway.
fn referent(w: &[String], i: usize) -> Option<Referent> {
    use Class as C;
    let before = if i > 0 { w[i - 1].as_str() } else { "" };
    let things = |c: &[Class]| Some(Referent::Things(c.to_vec()));
    match w[i].as_str() {
        "door" | "doors" | "doorway" | "doorways" | "opening" | "openings" | "entrance"
        | "entrances" | "entryway" | "entryways" | "entranceway" | "doorframe" => {
            Some(Referent::Door)
        }
        // "enter the room on your left", "the second room on your right".
        "room" | "rooms"
            if matches!(
                before,
                "the"
                    | "next"
                    | "first"
                    | "second"
                    | "third"
                    | "fourth"
                    | "fifth"
                    | "1st"
                    | "2nd"
                    | "3rd"
                    | "4th"
                    | "5th"
            ) =>
        {
            Some(Referent::Door)
        }
        "window" | "windows" => Some(Referent::Window),
        "chair" | "chairs" | "armchair" | "armchairs" => things(&[C::CHAIR]),
        "seat" | "seats" => things(&[C::CHAIR, C::SOFA]),
        "table" | "tables" | "desk" | "desks" => things(&[C::TABLE]),
        "nightstand" | "dresser" | "dressers" | "drawers" | "bureau" => {
            things(&[C::CHEST_OF_DRAWERS])
        }
        "picture" | "pictures" | "painting" | "paintings" | "artwork" | "artworks" | "art"
        | "frame" | "frames" => things(&[C::PICTURE]),
        "cabinet" | "cabinets" | "cupboard" | "cupboards" | "wardrobe" | "armoire" | "vanity"
        | "buffet" | "credenza" | "console" | "entertainment" | "storage" => things(&[C::CABINET]),
        "couch" | "couches" | "sofa" | "sofas" | "loveseat" | "settee" => things(&[C::SOFA]),
        "bed" | "beds" => things(&[C::BED]),
        "plant" | "plants" | "houseplant" | "planter" | "planters" => things(&[C::PLANT]),
        "sink" | "sinks" | "basin" => things(&[C::SINK]),
        "toilet" => things(&[C::TOILET]),
        "stool" | "stools" => things(&[C::STOOL]),
        "towel" | "towels" => things(&[C::TOWEL]),
        "mirror" | "mirrors" => things(&[C::MIRROR]),
        "tv" | "television" | "televisions" | "computer" | "computers" | "screen" | "screens"
        | "pc" => things(&[C::TV_MONITOR]),
        "shower" | "showers" => things(&[C::SHOWER]),
        "bathtub" | "bathtubs" | "tub" | "tubs" | "bath" => things(&[C::BATHTUB]),
        "counter" | "counters" | "countertop" | "countertops" => things(&[C::COUNTER]),
        "fireplace" | "fireplaces" => things(&[C::FIREPLACE]),
        // "tv stand"; "stand" alone is the verb ("stand still").
        "stand" if before == "tv" => things(&[C::CABINET]),
        "bookshelf" | "bookshelves" | "bookcase" | "bookcases" | "shelf" | "shelves"
        | "shelving" => things(&[C::SHELVING]),
        "ottoman" | "ottomans" | "footstool" | "footrest" | "bench" | "benches" => {
            things(&[C::SEATING])
        }
        "equipment" => things(&[C::GYM_EQUIPMENT]),
        "machine" | "machines" => things(&[C::APPLIANCES, C::GYM_EQUIPMENT]),
        "fridge" | "refrigerator" | "stove" | "stoves" | "oven" | "ovens" | "microwave"
        | "microwaves" | "kettle" | "washer" | "cooker" => things(&[C::APPLIANCES]),
        "lamp" | "lamps" | "fixture" | "chandelier" => things(&[C::LIGHTING]),
        "pillow" | "pillows" | "cushion" | "cushions" => things(&[C::CUSHION]),
        "curtain" | "curtains" | "drapery" | "drapes" => things(&[C::CURTAIN]),
        "whiteboard" | "board" | "boards" => things(&[C::BOARD_PANEL]),
        _ => None,
    }
}

/// One checked instruction: its text, how many turns and sides it says, and the check's
/// answer read as written and with the turns, or the sides, read the other way round.
struct Case {
    text: String,
    turns: usize,
    sides: usize,
    results: [Result<usize, String>; 3],
}

fn case(house: &House, route: &Route, text: &str) -> Case {
    let flips = [(false, false), (true, false), (false, true)];
    let said = read_sides(text).unwrap_or_default();
    Case {
        text: text.to_owned(),
        turns: said
            .iter()
            .filter(|s| matches!(s, Said::Turn { .. }))
            .count(),
        sides: said
            .iter()
            .filter(|s| matches!(s, Said::Side { .. }))
            .count(),
        results: flips.map(|f| check(house, route, text, f)),
    }
}

/// Every instruction is true of its route; and the check can fail: it catches most of the
/// instructions that say a turn when their turns are read the other way round, and most of
/// those that say a side when their sides are (as a speaker with a sign backwards would
/// write them).
fn assert_sides_true(cases: &[Case], least: usize) {
    assert!(cases.len() >= least, "only {} instructions", cases.len());
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|c| {
            c.results[0]
                .as_ref()
                .err()
                .map(|e| format!("{e}: {}", c.text))
        })
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} instructions say a wrong side, e.g.\n{}",
        wrong.len(),
        cases.len(),
        wrong[..wrong.len().min(8)].join("\n")
    );
    let caught = |says: &dyn Fn(&Case) -> bool, k: usize| {
        let of: Vec<&Case> = cases.iter().filter(|c| says(c)).collect();
        (
            of.iter().filter(|c| c.results[k].is_err()).count(),
            of.len(),
        )
    };
    let turns = caught(&|c| c.turns > 0, 1);
    let sides = caught(&|c| c.sides > 0, 2);
    eprintln!(
        "{} instructions; read backwards, caught: {} of {} saying a turn, {} of {} saying a side",
        cases.len(),
        turns.0,
        turns.1,
        sides.0,
        sides.1
    );
    assert!(
        turns.0 * 2 >= turns.1,
        "turns read backwards caught: {turns:?}"
    );
    assert!(
        sides.0 * 2 >= sides.1,
        "sides read backwards caught: {sides:?}"
    );
}

fn route_of(path: &sasra_episodes::PathSample) -> Route {
    Route {
        start_rotation: path.start.rotation,
        locations: path.locations.clone(),
        actions: path.actions.clone(),
        reference: path.reference.clone(),
    }
}

fn vec3(p: &[f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// The tiny benchmark as written: its houses, routes and instructions read back from the
/// files.
#[test]
fn the_tiny_benchmarks_lefts_and_rights_are_true_of_their_routes() {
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
            let truth = &gt[&e.episode_id];
            let q = e.start_rotation.map(|x| x as f32);
            let route = Route {
                start_rotation: Quat::from_xyzw(q[0], q[1], q[2], q[3]),
                locations: truth.locations.iter().map(vec3).collect(),
                actions: truth
                    .actions
                    .iter()
                    .map(|a| Action::from_index(usize::from(*a)).unwrap())
                    .collect(),
                reference: e
                    .reference_path
                    .as_ref()
                    .unwrap()
                    .iter()
                    .map(vec3)
                    .collect(),
            };
            cases.push(case(&house, &route, &e.instruction.instruction_text));
        }
    }
    assert_sides_true(&cases, 60);
}

/// More houses and more instructions per path than the tiny preset holds.
#[test]
fn lefts_and_rights_over_many_houses_are_true_of_their_routes() {
    let cfg = Preset::Tiny.config();
    let gen = GenConfig {
        min_rooms: 5,
        max_rooms: 9,
        ..GenConfig::default()
    };
    let mut cases = Vec::new();
    for seed in 60..80 {
        let house = generate(seed, &gen);
        let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
        let mut rng = Rng::new(seed);
        for path in sample_paths(&house, &grid, &cfg, 6, &mut rng).unwrap() {
            let route = route_of(&path);
            for text in describe_n(&house, &path, 6, &mut rng) {
                cases.push(case(&house, &route, &text));
            }
        }
    }
    assert_sides_true(&cases, 20 * 6 * 6);
}

/// The convention the check rests on, from the simulator: TURN_LEFT takes an agent facing -z
/// towards -x, which `signed_deg` calls positive, and a thing at -x is on its left.
#[test]
fn turn_left_is_counter_clockwise_about_up() {
    let house = generate(1, &GenConfig::default());
    let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
    let motion = MotionConfig {
        turn_angle_deg: 90.0,
        ..MotionConfig::default()
    };
    let pose = Pose::from_yaw(Vec3::ZERO, 0.0);
    let (left, _) = apply(&grid, &pose, Action::TurnLeft, &motion);
    let forward = left.rotation * Vec3::NEG_Z;
    assert!(forward.distance(Vec3::NEG_X) < 1e-5, "{forward}");
    assert!((signed_deg(Vec3::NEG_Z, forward) - 90.0).abs() < 1e-3);
    assert!(facing(90.0).distance(Vec3::NEG_X) < 1e-5);
    let at = Vec3::ZERO;
    assert!(on_side(at, (0.0, 0.0), Vec3::NEG_X, Hand::Left));
    assert!(on_side(at, (0.0, 0.0), Vec3::X, Hand::Right));
    assert!(!on_side(at, (0.0, 0.0), Vec3::X, Hand::Left));
}

#[test]
fn the_reader_finds_every_left_and_right_and_what_each_is_about() {
    let said = read_sides(
        "Turn left and pass the couch with the red pillows on your right. Looking to your \
         left, you will see a tv stand. Take a sharp right, then turn right twice, go through \
         the second door on your left, walk right up to the sink at your 3 o'clock.",
    )
    .unwrap();
    let side = |hand, what, word: &str| Said::Side {
        hand,
        what,
        word: word.into(),
    };
    assert_eq!(
        said,
        [
            Said::Turn {
                hand: Hand::Left,
                times: 1
            },
            side(Hand::Right, Referent::Things(vec![Class::SOFA]), "couch"),
            side(
                Hand::Left,
                Referent::Things(vec![Class::TV_MONITOR, Class::CABINET]),
                "tv stand"
            ),
            Said::Turn {
                hand: Hand::Right,
                times: 1
            },
            Said::Turn {
                hand: Hand::Right,
                times: 2
            },
            side(Hand::Left, Referent::Door, "door"),
            side(Hand::Right, Referent::Things(vec![Class::SINK]), "sink"),
        ]
    );
    assert!(read_sides("Walk left of the table.").is_err());
}

/// Every name the speaker may give a thing holds a word this check reads.
#[test]
fn every_name_the_speaker_uses_is_read() {
    for name in sasra_episodes::speaker::thing_names() {
        let w = words(name);
        assert!(
            first_named(&w, 0, w.len()).is_some(),
            "{name:?} names nothing this check knows"
        );
    }
}
