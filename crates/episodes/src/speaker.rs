//! The rule-based speaker: from a path and its house, an instruction naming what a person
//! would — the room left, the turns, the rooms entered, landmarks passed and the object the goal
//! is beside ("Exit the bedroom and turn left. Walk down the hallway past the plant and stop
//! next to the sink in the bathroom.").
//!
//! Every part has several phrasings drawn from the `Rng`, so one path gets several different
//! instructions; every word is in the VLN-CE R2R vocabulary (a test tokenises many).

use crate::PathSample;
use glam::Vec3;
use sasra_scene::{Class, House, Object, Rng, RoomType};

/// Objects closer than this to the route (m) are landmarks it passes.
const LANDMARK_M: f32 = 1.2;
/// Heading changes below this (degrees) are not turns worth saying.
const TURN_MIN_DEG: f32 = 35.0;
/// How often a landmark a leg passes is said; people name some, not all (R2R instructions
/// average 26.6 words).
const SAY_LANDMARK: f64 = 0.4;
/// How often a slight turn is said; sharp turns always are.
const SAY_SLIGHT_TURN: f64 = 0.35;

/// The words a person calls an object of this class, `None` for classes nobody would name as
/// a landmark (walls, cushions, lamps, "misc").
///
/// ```
/// use sasra_scene::Class;
/// use sasra_episodes::speaker::object_name;
/// assert_eq!(object_name(Class::TV_MONITOR), Some("tv"));
/// assert_eq!(object_name(Class::WALL), None);
/// ```
pub fn object_name(class: Class) -> Option<&'static str> {
    names(class, RoomType::LivingRoom).first().copied()
}

/// Every name of `class` in a room of type `room` (appliances are a fridge in a kitchen and a
/// washing machine in a laundry room), most common first.
fn names(class: Class, room: RoomType) -> &'static [&'static str] {
    match class {
        Class::CHAIR => &["chair"],
        Class::TABLE => &["table"],
        Class::PICTURE => &["picture", "painting"],
        Class::CABINET => &["cabinet"],
        Class::SOFA => &["couch", "sofa"],
        Class::BED => &["bed"],
        Class::CHEST_OF_DRAWERS => &["dresser"],
        Class::PLANT => &["plant", "potted plant"],
        Class::SINK => &["sink"],
        Class::TOILET => &["toilet"],
        Class::STOOL => &["stool"],
        Class::TOWEL => &["towel"],
        Class::MIRROR => &["mirror"],
        Class::TV_MONITOR => &["tv", "television"],
        Class::SHOWER => &["shower"],
        Class::BATHTUB => &["bathtub", "tub"],
        Class::COUNTER => &["counter"],
        Class::FIREPLACE => &["fireplace"],
        Class::SHELVING => &["shelves", "bookshelf"],
        Class::SEATING => &["bench"],
        Class::GYM_EQUIPMENT => &["exercise equipment"],
        Class::APPLIANCES if room == RoomType::Laundry => &["washing machine", "washer"],
        Class::APPLIANCES => &["fridge", "refrigerator"],
        _ => &[],
    }
}

/// A heading change, sorted into what a person would say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    SlightLeft,
    Left,
    SlightRight,
    Right,
    Around,
}

impl Turn {
    fn is_left(self) -> bool {
        matches!(self, Turn::SlightLeft | Turn::Left)
    }

    fn is_slight(self) -> bool {
        matches!(self, Turn::SlightLeft | Turn::SlightRight)
    }

    /// Whether to say this turn: sharp ones always, slight ones now and then.
    fn said(turn: Option<Turn>, rng: &mut Rng) -> Option<Turn> {
        turn.filter(|t| !t.is_slight() || rng.chance(SAY_SLIGHT_TURN))
    }

    /// `deg` is the signed change, left positive.
    fn from_deg(deg: f32) -> Option<Turn> {
        let a = deg.abs();
        let left = deg > 0.0;
        match a {
            _ if a < TURN_MIN_DEG => None,
            _ if a < 65.0 => Some(if left {
                Turn::SlightLeft
            } else {
                Turn::SlightRight
            }),
            _ if a < 140.0 => Some(if left { Turn::Left } else { Turn::Right }),
            _ => Some(Turn::Around),
        }
    }

    fn phrase(self, rng: &mut Rng) -> &'static str {
        let options: &[&str] = match self {
            Turn::Left => &[
                "turn left",
                "make a left",
                "take a left",
                "turn to the left",
            ],
            Turn::Right => &[
                "turn right",
                "make a right",
                "take a right",
                "turn to the right",
            ],
            Turn::SlightLeft => &["turn slightly left", "bear left", "veer left"],
            Turn::SlightRight => &["turn slightly right", "bear right", "veer right"],
            Turn::Around => &["turn around", "turn around", "make a u-turn"],
        };
        pick(rng, options)
    }
}

/// The part of the route inside one room.
#[derive(Clone, Debug)]
struct Leg {
    /// Index of the room in the house.
    room_id: usize,
    room: RoomType,
    /// The sharpest turn made in the room.
    turn: Option<Turn>,
    /// Names of the objects passed in the room, in the order passed.
    landmarks: Vec<&'static str>,
}

/// What the speaker knows about a path.
#[derive(Clone, Debug)]
struct Facts {
    first_turn: Option<Turn>,
    legs: Vec<Leg>,
    goal: &'static str,
    goal_room: RoomType,
}

/// Writes one instruction for `path` through `house`.
pub fn describe(house: &House, path: &PathSample, rng: &mut Rng) -> String {
    let facts = facts(house, path, rng);
    let sentences = compose(&facts, rng);
    sentences
        .iter()
        .map(|s| sentence(s))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `n` instructions for `path`, each different from the ones before where the phrasings allow.
pub fn describe_n(house: &House, path: &PathSample, n: usize, rng: &mut Rng) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(n);
    for _ in 0..n {
        let mut text = describe(house, path, rng);
        for _ in 0..8 {
            if !out.contains(&text) {
                break;
            }
            text = describe(house, path, rng);
        }
        out.push(text);
    }
    out
}

fn facts(house: &House, path: &PathSample, rng: &mut Rng) -> Facts {
    let goal_object = house.object(path.goal_object);
    let goal_room = goal_object
        .and_then(|o| house.rooms.get(o.room))
        .map_or(RoomType::Hallway, |r| r.room_type);
    let goal = goal_object
        .map(|o| names(o.class, goal_room))
        .filter(|n| !n.is_empty())
        .map_or("goal", |n| pick(rng, n));
    let (mut legs, leg_of) = legs(house, &path.locations);
    add_turns(&mut legs, &leg_of, path);
    add_landmarks(house, path, &mut legs, &leg_of, rng);
    Facts {
        first_turn: first_turn(path),
        legs,
        goal,
        goal_room,
    }
}

/// The rooms the route goes through, in order, and for each location the leg it is in.
fn legs(house: &House, locations: &[Vec3]) -> (Vec<Leg>, Vec<usize>) {
    let mut legs: Vec<Leg> = Vec::new();
    let mut last_room = None;
    let mut leg_of = Vec::with_capacity(locations.len());
    for p in locations {
        if let Some(room) = house.room_at(p.x, p.z) {
            if last_room != Some(room.id) {
                last_room = Some(room.id);
                legs.push(Leg {
                    room_id: room.id,
                    room: room.room_type,
                    turn: None,
                    landmarks: Vec::new(),
                });
            }
        }
        leg_of.push(legs.len().saturating_sub(1));
    }
    if legs.is_empty() {
        legs.push(Leg {
            room_id: usize::MAX,
            room: RoomType::Hallway,
            turn: None,
            landmarks: Vec::new(),
        });
    }
    (legs, leg_of)
}

/// The signed heading change from `a` to `b` on the floor (degrees, left positive: a turn
/// about +y, which takes -z towards -x).
fn heading_change_deg(a: Vec3, b: Vec3) -> f32 {
    let cross = a.z * b.x - a.x * b.z;
    let dot = a.x * b.x + a.z * b.z;
    cross.atan2(dot).to_degrees()
}

/// The turn from the start heading to the route's first leg.
fn first_turn(path: &PathSample) -> Option<Turn> {
    let first = *path.reference.get(1)? - path.reference[0];
    Turn::from_deg(heading_change_deg(path.start.forward(), first))
}

fn add_turns(legs: &mut [Leg], leg_of: &[usize], path: &PathSample) {
    let r = &path.reference;
    let mut sharpest = vec![0.0f32; legs.len()];
    for i in 1..r.len().saturating_sub(1) {
        let deg = heading_change_deg(r[i] - r[i - 1], r[i + 1] - r[i]);
        let leg = leg_of[nearest_index(&path.locations, r[i])];
        if deg.abs() > sharpest[leg].abs() {
            sharpest[leg] = deg;
        }
    }
    for (leg, deg) in legs.iter_mut().zip(sharpest) {
        leg.turn = Turn::from_deg(deg);
    }
}

fn nearest_index(points: &[Vec3], p: Vec3) -> usize {
    points
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.distance(p).total_cmp(&b.1.distance(p)))
        .map_or(0, |(i, _)| i)
}

fn add_landmarks(
    house: &House,
    path: &PathSample,
    legs: &mut [Leg],
    leg_of: &[usize],
    rng: &mut Rng,
) {
    // Another object of the goal's class would make the goal ambiguous ("past the picture
    // ... stop by the painting").
    let goal_class = house.object(path.goal_object).map(|o| o.class);
    let mut passed: Vec<(usize, &Object)> = house
        .objects
        .iter()
        .filter(|o| Some(o.class) != goal_class && object_name(o.class).is_some())
        .filter_map(|o| closest_pass(path, o).map(|i| (i, o)))
        .collect();
    passed.sort_by_key(|(i, o)| (*i, o.instance));
    for (i, o) in passed {
        let room = house
            .rooms
            .get(o.room)
            .map_or(RoomType::Hallway, |r| r.room_type);
        let name = pick(rng, names(o.class, room));
        let leg = &mut legs[leg_of[i]];
        // Named in the leg of the room it stands in, not where it is first glimpsed through a
        // doorway.
        if leg.room_id == o.room && !leg.landmarks.contains(&name) {
            leg.landmarks.push(name);
        }
    }
}

/// The index of the route location nearest the object, if the route passes within
/// [`LANDMARK_M`] of its footprint.
fn closest_pass(path: &PathSample, object: &Object) -> Option<usize> {
    path.locations
        .iter()
        .enumerate()
        .map(|(i, p)| (i, crate::sample::footprint_distance(object, *p)))
        .filter(|(_, d)| *d < LANDMARK_M)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// The instruction as sentences, each a list of clauses.
fn compose(f: &Facts, rng: &mut Rng) -> Vec<Vec<String>> {
    let last = f.legs.len() - 1;
    let mut first = Vec::new();
    let first_turn = Turn::said(f.first_turn, rng);
    if let Some(t) = first_turn {
        first.push(t.phrase(rng).to_owned());
    }
    let mut start = f.legs[0].clone();
    // "Turn left, turn left and exit" reads as one turn said twice.
    if first_turn.is_some_and(|a| start.turn.is_some_and(|b| a.is_left() == b.is_left())) {
        start.turn = None;
    }
    let start = &start;
    if last == 0 {
        first.extend(within_room(start, rng));
        first.push(stop_clause(f, true, rng));
        return vec![first];
    }
    first.extend(leaving(start, rng));
    let mut rest = Vec::new();
    for leg in &f.legs[1..last] {
        rest.extend(passing(leg, rng));
    }
    let end = &f.legs[last];
    let said_room = rng.chance(0.5);
    if said_room {
        rest.push(entering(end.room, rng));
    }
    rest.extend(said_landmark(end, rng).map(|l| past(l, rng)));
    rest.extend(Turn::said(end.turn, rng).map(|t| t.phrase(rng).to_owned()));
    rest.push(stop_clause(f, !said_room, rng));
    let mut sentences = vec![first];
    sentences.extend(rest.chunks(3).map(<[String]>::to_vec));
    sentences
}

/// Clauses for the start room when the route leaves it.
fn leaving(leg: &Leg, rng: &mut Rng) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(l) = said_landmark(leg, rng) {
        out.push(past(l, rng));
    }
    if let Some(t) = Turn::said(leg.turn, rng) {
        out.push(t.phrase(rng).to_owned());
    }
    let verb = pick(
        rng,
        &["exit", "leave", "walk out of", "go out of", "head out of"],
    );
    out.push(format!("{verb} the {}", leg.room.name()));
    out
}

/// Clauses for a room the route goes through.
fn passing(leg: &Leg, rng: &mut Rng) -> Vec<String> {
    let room = leg.room.name();
    let mut clause = if leg.room == RoomType::Hallway {
        pick(
            rng,
            &[
                "walk down the hallway",
                "go down the hall",
                "continue through the hallway",
                "follow the hallway",
                "walk along the hallway",
            ],
        )
        .to_owned()
    } else {
        let verb = pick(
            rng,
            &["walk through", "go through", "cross", "pass through"],
        );
        format!("{verb} the {room}")
    };
    if let Some(l) = said_landmark(leg, rng) {
        clause.push_str(&format!(" past the {l}"));
    }
    let mut out = vec![clause];
    out.extend(Turn::said(leg.turn, rng).map(|t| t.phrase(rng).to_owned()));
    out
}

/// Clauses for a route that never leaves the start room.
fn within_room(leg: &Leg, rng: &mut Rng) -> Vec<String> {
    let mut out = vec![pick(
        rng,
        &[
            "walk forward",
            "walk straight ahead",
            "go straight",
            "move forward",
        ],
    )
    .to_owned()];
    if let Some(l) = said_landmark(leg, rng) {
        out.push(past(l, rng));
    }
    out.extend(Turn::said(leg.turn, rng).map(|t| t.phrase(rng).to_owned()));
    out
}

/// The first landmark of the leg, now and then.
fn said_landmark<'a>(leg: &'a Leg, rng: &mut Rng) -> Option<&'a str> {
    leg.landmarks
        .first()
        .copied()
        .filter(|_| rng.chance(SAY_LANDMARK))
}

fn entering(room: RoomType, rng: &mut Rng) -> String {
    let verb = pick(
        rng,
        &["enter", "go into", "walk into", "step into", "head into"],
    );
    format!("{verb} the {}", room.name())
}

fn past(landmark: &str, rng: &mut Rng) -> String {
    let verb = pick(rng, &["walk past", "go past", "pass", "walk by"]);
    format!("{verb} the {landmark}")
}

fn stop_clause(f: &Facts, name_room: bool, rng: &mut Rng) -> String {
    let verb = pick(
        rng,
        &[
            "stop next to",
            "wait by",
            "stop in front of",
            "stop beside",
            "wait near",
            "stop by",
            "stop when you reach",
            "wait once you get to",
        ],
    );
    let mut clause = format!("{verb} the {}", f.goal);
    if name_room {
        clause.push_str(&format!(" in the {}", f.goal_room.name()));
    }
    clause
}

/// Joins clauses ("a, b and c"), capitalised, with a full stop.
fn sentence(clauses: &[String]) -> String {
    let mut text = match clauses {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    };
    if let Some(first) = text.get(..1) {
        text = first.to_uppercase() + &text[1..];
    }
    text.push('.');
    text
}

fn pick<'a>(rng: &mut Rng, options: &[&'a str]) -> &'a str {
    rng.choose(options).copied().unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{sample_paths, vocab, Preset};
    use sasra_nav::{NavConfig, NavGrid};
    use sasra_scene::gen::{generate, GenConfig};

    #[test]
    fn left_is_positive() {
        let forward = Vec3::NEG_Z;
        assert!((heading_change_deg(forward, Vec3::NEG_X) - 90.0).abs() < 1e-4);
        assert!((heading_change_deg(forward, Vec3::X) + 90.0).abs() < 1e-4);
        assert_eq!(Turn::from_deg(170.0), Some(Turn::Around));
        assert_eq!(Turn::from_deg(-50.0), Some(Turn::SlightRight));
        assert_eq!(Turn::from_deg(10.0), None);
    }

    #[test]
    fn sentences_join_clauses() {
        let c = ["exit the bedroom", "turn left", "stop"].map(String::from);
        assert_eq!(sentence(&c), "Exit the bedroom, turn left and stop.");
        assert_eq!(sentence(&c[..1]), "Exit the bedroom.");
    }

    /// Many instructions over several houses: every word is in the R2R vocabulary.
    #[test]
    fn every_word_is_in_the_vocabulary() {
        let vocab = vocab();
        let cfg = Preset::Tiny.config();
        let gen = GenConfig {
            min_rooms: 5,
            ..GenConfig::default()
        };
        let mut checked = 0;
        for seed in 0..3 {
            let house = generate(seed, &gen);
            let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
            let mut rng = Rng::new(seed);
            let paths = sample_paths(&house, &grid, &cfg, 8, &mut rng).unwrap();
            for path in &paths {
                for text in describe_n(&house, path, 12, &mut rng) {
                    let tokens = vocab.tokenize_and_index(&text);
                    assert!(!tokens.contains(&sasra_data::UNK_INDEX), "{text}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 3 * 8 * 12);
    }

    #[test]
    fn every_phrase_word_is_in_the_vocabulary() {
        let vocab = vocab();
        let classes = (0..=40).filter_map(Class::from_id);
        let mut words: Vec<&str> = classes
            .flat_map(|c| [names(c, RoomType::Kitchen), names(c, RoomType::Laundry)])
            .flatten()
            .flat_map(|n| n.split(' '))
            .collect();
        let rooms = [
            RoomType::Bedroom,
            RoomType::Bathroom,
            RoomType::Kitchen,
            RoomType::LivingRoom,
            RoomType::DiningRoom,
            RoomType::Hallway,
            RoomType::Office,
            RoomType::Laundry,
        ];
        words.extend(rooms.iter().flat_map(|r| r.name().split(' ')));
        for w in words {
            assert_ne!(vocab.index_of(w), sasra_data::UNK_INDEX, "{w}");
        }
    }
}
