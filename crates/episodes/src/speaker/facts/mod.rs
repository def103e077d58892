//! What the speaker knows about a path, all measured from the house and the route: the rooms
//! it goes through ([`route`]: turns, doorways and which of them), the landmarks it passes
//! ([`landmarks`]: what they look like, on which side, where in the room, what is on, above or
//! around them) and how it starts and ends ([`ends`]).

mod ends;
mod geom;
mod landmarks;
mod route;

use super::look::{look_of, Look};
use super::turn::Turn;
use crate::PathSample;
use sasra_scene::{House, Object, RoomType, Solid};
use std::collections::BTreeMap;

pub(super) use geom::Side;

/// A turn of the route, at the route location nearest where it turns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TurnFact {
    pub turn: Turn,
    pub deg: f32,
    pub index: usize,
    /// It turns at a short end of an elongated room ("at the end of the hallway").
    pub at_end: bool,
    /// It turns within a metre of entering the room ("immediately turn left").
    pub on_entering: bool,
    /// It turns about halfway along an elongated room ("halfway down the hallway").
    pub halfway: bool,
}

/// Where an object stands in its room.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Spot {
    Corner,
    AgainstWall,
    Middle,
    ByWindow,
}

/// What lies on an object, and was not named itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Held {
    Items,
    Books,
    Clothes,
}

/// How an object relates to another thing beside it.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Relation {
    /// It stands on the other (a tv on its stand).
    On(Look),
    /// It hangs above the other (a picture over the bed).
    Above(Look),
    /// So many of the others stand around or lie on it (chairs at a table, pillows on a
    /// couch).
    With(Look, usize),
    /// One of the others stands either side of it (a bed between two nightstands).
    Flanked(Look),
    /// Small things lie on or in it.
    Holding(Held),
    /// A cover of this colour lies over it (a bed's blanket).
    Covered(&'static [&'static str]),
    /// Its shade is of this colour (a lamp's).
    Shaded(&'static [&'static str]),
    /// The other hangs on the wall above it (the bed under a picture).
    Below(Look),
    /// The other stands right beside it (a plant next to the couch).
    Beside(Look),
}

/// A landmark the route passes: one object, or several alike side by side.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Landmark {
    pub look: Look,
    pub count: usize,
    pub side: Option<Side>,
    /// The route location nearest it.
    pub index: usize,
    pub spot: Option<Spot>,
    pub rel: Option<Relation>,
    /// It is straight ahead a few metres before the route reaches it ("walk towards the
    /// couch").
    pub toward: bool,
}

/// What happens in a room, in route order.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Event {
    Turn(TurnFact),
    Pass(Landmark),
}

impl Event {
    pub(super) fn index(&self) -> usize {
        match self {
            Event::Turn(t) => t.index,
            Event::Pass(l) => l.index,
        }
    }
}

/// The doorway a leg leaves by.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Exit {
    /// Its side as the route approaches it.
    pub side: Option<Side>,
    /// Its place among the doorways on that side the route walks by in the room (1 = first).
    pub ordinal: Option<usize>,
    /// Doorways of the room the route walks by before it, on the left and on the right.
    pub passed: [usize; 2],
    /// At a short end of an elongated room ("the door at the end of the hallway").
    pub at_end: bool,
    /// An open door leaf stands beside it.
    pub open_door: bool,
    /// No other doorway of the room is nearer where the route enters it.
    pub nearest: bool,
    /// The room has no other doorway but the one the route came in by.
    pub only: bool,
    /// It is in the wall across the room from the doorway the route came in by.
    pub across: bool,
    /// A thing standing right beside it, near the route ("the door next to the plant").
    pub next_to: Option<Look>,
    /// The first route location past it.
    pub index: usize,
}

/// The part of the route inside one room.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Leg {
    pub room: RoomType,
    /// Words true of the room's size and shape ("large", "long", "narrow").
    pub room_words: Vec<&'static str>,
    pub events: Vec<Event>,
    pub exit: Option<Exit>,
    /// Route locations `first..=last` are in it.
    pub first: usize,
    pub last: usize,
    /// The route goes along most of an elongated room ("the whole hallway").
    pub whole: bool,
    /// Pictures hang along the route through it ("a hallway lined with pictures").
    pub pictures: usize,
    /// The colour of its floor, when one is clear.
    pub floor: &'static [&'static str],
    room_id: usize,
}

impl Leg {
    /// The room's index in the house.
    pub(super) fn id(&self) -> usize {
        self.room_id
    }
}

/// How the route starts: what the agent faces and has behind it before it moves.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Start {
    pub facing: Option<Look>,
    pub behind: Option<Look>,
}

/// Where the route ends.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Goal {
    pub look: Look,
    pub room: RoomType,
    /// The goal object's side when the agent stops, facing as it last moved.
    pub side: Option<Side>,
    pub spot: Option<Spot>,
    pub rel: Option<Relation>,
    /// Other objects beside the stopping point, each to one side.
    pub beside: Vec<(Look, Side)>,
    /// An object right behind the stopping point.
    pub behind: Option<Look>,
    /// An object on the far side of the stopping point from the goal object.
    pub between: Option<Look>,
    /// The goal is a bed and the stop is past its foot end.
    pub foot_of_bed: bool,
    /// The goal is a bed and the stop is beside its head end.
    pub head_of_bed: bool,
    /// The stopping point is far from every wall.
    pub middle: bool,
    /// Objects called what the goal is called that the route passes before it ("stop at the
    /// second picture").
    pub passed_alike: usize,
}

/// Everything the speaker may say about a path.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Facts {
    pub start: Start,
    pub start_turn: Option<TurnFact>,
    pub legs: Vec<Leg>,
    pub goal: Goal,
    /// Route length from the start to each location (m).
    pub along_m: Vec<f32>,
}

/// The house as the speaker reads it: each object's look and solids, found once.
struct Scene<'a> {
    house: &'a House,
    /// Named objects with their looks, in house order.
    named: Vec<(&'a Object, Look)>,
    solids: BTreeMap<u32, Vec<&'a Solid>>,
}

impl<'a> Scene<'a> {
    fn new(house: &'a House) -> Scene<'a> {
        let mut solids: BTreeMap<u32, Vec<&Solid>> = BTreeMap::new();
        for s in &house.solids {
            solids.entry(s.instance).or_default().push(s);
        }
        let named = house
            .objects
            .iter()
            .filter_map(|o| {
                let room = room_type(house, o.room);
                let parts = solids.get(&o.instance).map_or(&[][..], Vec::as_slice);
                look_of(o, room, parts).map(|l| (o, l))
            })
            .collect();
        Scene {
            house,
            named,
            solids,
        }
    }

    fn look(&self, instance: u32) -> Option<&Look> {
        self.named
            .iter()
            .find(|(o, _)| o.instance == instance)
            .map(|(_, l)| l)
    }

    fn solids_of(&self, instance: u32) -> &[&'a Solid] {
        self.solids.get(&instance).map_or(&[], Vec::as_slice)
    }
}

fn room_type(house: &House, id: usize) -> RoomType {
    house
        .rooms
        .get(id)
        .map_or(RoomType::Hallway, |r| r.room_type)
}

/// Everything the speaker may say about `path` through `house`.
pub(super) fn gather(house: &House, path: &PathSample) -> Facts {
    let scene = Scene::new(house);
    let locs = &path.locations;
    let mut legs = route::legs(house, locs);
    route::add_turns(house, &mut legs, path);
    landmarks::add(&scene, path, &mut legs);
    route::add_exits(&scene, &mut legs, locs);
    for leg in &mut legs {
        leg.events.sort_by_key(Event::index);
    }
    let mut along_m = Vec::with_capacity(locs.len());
    let mut total = 0.0;
    for (i, p) in locs.iter().enumerate() {
        if i > 0 {
            total += p.distance(locs[i - 1]);
        }
        along_m.push(total);
    }
    Facts {
        start: ends::start(&scene, path),
        start_turn: route::start_turn(path),
        legs,
        goal: ends::goal(&scene, path),
        along_m,
    }
}

/// A look for a goal object nobody has a name for (never drawn by the sampler, which draws
/// goals among named classes).
fn unnamed() -> Look {
    Look {
        class: sasra_scene::Class::VOID,
        names: &[],
        colour: &[],
        size: Vec::new(),
        on_wall: false,
        overhead: false,
    }
}
