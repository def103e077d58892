//! The start and each room of the route: arriving, the turns and landmarks in it, and the
//! doorway out.

use super::Writer;
use crate::speaker::facts::{Event, Facts, Landmark, Leg, Side, TurnFact};
use crate::speaker::phrases::*;
use crate::speaker::turn::Turn;
use sasra_scene::RoomType;

/// A turn this close after a landmark (route locations) is said at it ("turn left after the
/// couch").
const TURN_AT_LANDMARK: usize = 6;
/// A turn this close before the doorway (route locations) is said with it ("turn left into
/// the kitchen").
const TURN_AT_DOOR: usize = 8;
/// A second turn the same way this close after the first (route locations) is said with it
/// ("turn left twice").
const TURN_AGAIN: usize = 6;

impl Writer<'_> {
    pub(super) fn turn_words(&mut self, t: &TurnFact) -> String {
        let options = t.turn.phrases(t.deg);
        let mut p = self.pick(&options).to_owned();
        let same = self
            .last_turn
            .is_some_and(|(last, since)| since && last == t.turn && t.turn != Turn::Around);
        if same && self.rng.chance(0.5) {
            p.push(' ');
            p.push_str(self.pick(AGAIN));
        }
        self.last_turn = Some((t.turn, false));
        p
    }

    /// Says a turn as a clause of its own, where it happens when that is worth saying.
    fn say_turn(&mut self, t: &TurnFact, leg: &Leg) {
        let walked = self.along_m[t.index] - self.along_m[self.said_at.min(t.index)];
        if walked >= 2.0 && self.chance(0.1, 0.35) {
            // Nothing said since: the walk to the turn is as long as the route between.
            let how_far = self.distance(walked);
            if self.rng.chance(0.4) {
                self.open(format!("after {how_far}"));
            } else {
                let go = self.pick(FORWARD);
                self.clause(format!("{go} {how_far}"));
            }
        }
        self.said_at = t.index;
        let p = self.turn_words(t);
        if t.on_entering && self.rng.chance(0.4) {
            match t.turn.plain_side().filter(|_| self.rng.chance(0.4)) {
                Some(side) => {
                    let now = self.pick(IMMEDIATE);
                    self.clause(format!("{now} {side}"));
                }
                None => {
                    let now = self.pick(ON_ENTERING);
                    self.clause(format!("{now} {p}"));
                }
            }
        } else if t.halfway && self.rng.chance(0.5) {
            let half = self.pick(HALFWAY);
            let room = self.pick(room_names(leg.room));
            self.open(format!("{half} {room}"));
            self.clause(p);
        } else if t.at_end && self.rng.chance(0.5) {
            let end = self.pick(AT_END);
            let room = self.pick(room_names(leg.room));
            if self.rng.chance(0.5) {
                self.open(format!("{end} {room}"));
                self.clause(p);
            } else {
                self.clause(format!("{p} {end} {room}"));
            }
        } else if self.rng.chance(0.08) {
            let must = self.pick(MUST);
            self.clause(format!("{must} {p}"));
        } else {
            self.clause(p);
        }
        self.last_turn = Some((t.turn, false));
    }

    /// Now and then what the start looks like: the room, what the agent faces or has behind.
    pub(super) fn start(&mut self, f: &Facts) {
        let room = &f.legs[0];
        match self.rng.range_usize(0, 6) {
            0 | 1 if self.chance(0.0, 0.4) => {
                let r = self.room(room);
                if self.rng.chance(0.5) {
                    let s = self.pick(START_IN);
                    self.sentence(format!("{s} {r}"));
                } else {
                    let s = self.pick(STARTING_IN);
                    self.open(format!("{s} {r}"));
                }
            }
            2 if f.start.facing.is_some() && self.chance(0.1, 0.4) => {
                let thing = f
                    .start
                    .facing
                    .as_ref()
                    .map(|l| self.describe(l, 1, None, None, true))
                    .unwrap_or_default();
                let s = self.pick(FACING);
                self.sentence(format!("{s} {thing}"));
            }
            3 if f.start.behind.is_some() && self.chance(0.1, 0.4) => {
                let thing = f
                    .start
                    .behind
                    .as_ref()
                    .map(|l| self.describe(l, 1, None, None, true))
                    .unwrap_or_default();
                if self.rng.chance(0.5) {
                    let s = self.pick(IS_BEHIND);
                    self.sentence(format!("{thing} {s}"));
                } else {
                    let s = self.pick(BACK_TO);
                    self.open(format!("{s} {thing}"));
                }
            }
            _ if self.chance(0.0, 0.25) => {
                let b = self.pick(BEGIN).to_owned();
                self.open(b);
            }
            _ => {}
        }
        let start = f.start_turn.filter(|t| {
            if t.turn.is_slight() {
                self.chance(0.15, 0.3)
            } else {
                self.chance(0.75, 0.25)
            }
        });
        if let Some(t) = start {
            let p = self.turn_words(&t);
            self.clause(p);
        }
    }

    /// A start with no turn and nothing to pass first walks on ("walk forward about three
    /// metres").
    pub(super) fn start_room(&mut self, f: &Facts, leg: &Leg) {
        let first_turn = leg.events.first().and_then(|e| match e {
            Event::Turn(t) => Some(t.index),
            Event::Pass(_) => None,
        });
        let Some(i) = first_turn else {
            if leg.exit.is_none() && self.chance(0.1, 0.4) {
                let p = self.pick(FORWARD).to_owned();
                self.clause(p);
            }
            return;
        };
        if self.chance(0.15, 0.4) {
            let d = f.along_m[i] - f.along_m[leg.first];
            let how_far = self.distance(d);
            if d >= 2.0 && self.rng.chance(0.3) {
                self.open(format!("after {how_far}"));
            } else {
                let p = self.pick(FORWARD);
                self.clause(format!("{p} {how_far}"));
            }
        }
    }

    /// Says the arrival in a leg's room unless the doorway already did; true when the room
    /// was named.
    pub(super) fn arrive(
        &mut self,
        f: &Facts,
        leg: &Leg,
        named_on_entry: bool,
        last: bool,
    ) -> bool {
        let hallway = leg.room == RoomType::Hallway;
        let walk_it = hallway && !last && self.chance(0.1, 0.5);
        if named_on_entry && !walk_it {
            return true;
        }
        let say = if last {
            self.chance(0.45, 0.5)
        } else {
            self.chance(0.15, 0.6)
        };
        if !named_on_entry && !walk_it && !say {
            return false;
        }
        let room = self.room(leg);
        if walk_it {
            self.walk_along(f, leg, room);
            return true;
        }
        let has_more = !leg.events.is_empty() || last;
        match self.rng.range_usize(0, 4) {
            0 if has_more => {
                let o = self.pick(ONCE_IN);
                self.open(format!("{o} {room}"));
            }
            1 => {
                let e = self.pick(ENTER_FUTURE);
                self.sentence(format!("{e} {room}"));
            }
            2 if !last => {
                let v = self.pick(THROUGH);
                self.clause(format!("{v} {room}"));
            }
            _ => {
                let e = self.pick(ENTER);
                let mut c = format!("{e} {room}");
                let first_thing = leg.events.iter().find_map(|e| match e {
                    Event::Pass(l) if !l.look.overhead => Some(l),
                    _ => None,
                });
                let rank = leg.room_words.iter().find(|w| RANKS.contains(w));
                if let Some(rank) = rank.filter(|_| self.chance(0.05, 0.3)) {
                    let of = self.pick(ROOM_IN_HOUSE);
                    c.push_str(&format!(", the {rank} {of}"));
                } else if !leg.floor.is_empty() && self.chance(0.05, 0.3) {
                    let colour = self.pick(leg.floor);
                    let floor = self.pick(FLOORS);
                    c.push_str(&format!(" with the {colour} {floor}"));
                } else if let Some(l) = first_thing.filter(|_| self.chance(0.0, 0.3)) {
                    // The first thing passed in it, so the order of things said holds.
                    let has = self.pick(HAS);
                    let thing = self.describe(&l.look, l.count, None, None, false);
                    c.push_str(&format!(", {has} {thing}"));
                }
                self.clause(c);
            }
        }
        true
    }

    /// "walk down the long hallway lined with pictures", "walk the entire length of the hall".
    fn walk_along(&mut self, f: &Facts, leg: &Leg, room: String) {
        if !leg.whole && leg.pictures < 2 && self.rng.chance(0.2) {
            let o = self.pick(FOLLOWING);
            self.open(format!("{o} {room}"));
            return;
        }
        let mut c = if leg.whole && self.rng.chance(0.5) {
            format!("{} {room}", self.pick(ALONG_WHOLE))
        } else {
            format!("{} {room}", self.pick(ALONG))
        };
        if leg.pictures >= 2 && self.chance(0.1, 0.5) {
            c.push(' ');
            c.push_str(self.pick(LINED));
        } else {
            // Only a room crossed without a turn is walked "for about n meters".
            let d = f.along_m[leg.last] - f.along_m[leg.first];
            if leg.events.is_empty() && d >= 2.0 && self.chance(0.0, 0.4) {
                c.push_str(" for ");
                c.push_str(&self.distance(d));
            }
        }
        self.clause(c);
    }

    /// Says the leg's turns and some of its landmarks in route order; returns a turn left to
    /// say with the doorway that follows it.
    pub(super) fn events(&mut self, leg: &Leg, last: bool) -> Option<TurnFact> {
        let mut said_here = 0;
        let mut i = 0;
        while i < leg.events.len() {
            match &leg.events[i] {
                Event::Turn(t) => {
                    let at_door = !last
                        && i + 1 == leg.events.len()
                        && t.turn != Turn::Around
                        && leg
                            .exit
                            .as_ref()
                            .is_some_and(|e| t.index + TURN_AT_DOOR >= e.index);
                    if at_door {
                        return Some(*t);
                    }
                    let say = match t.turn {
                        _ if t.turn.is_slight() => self.chance(0.1, 0.3),
                        Turn::Around => true,
                        _ => self.chance(0.5, 0.5),
                    };
                    let repeat = self
                        .last_turn
                        .is_some_and(|(l, since)| l == t.turn && !since)
                        && t.index < 6;
                    // The same turn again right after ("turn left twice").
                    let twice = match leg.events.get(i + 1) {
                        Some(Event::Turn(u)) => {
                            u.turn == t.turn
                                && u.index <= t.index + TURN_AGAIN
                                && !t.turn.is_slight()
                                && t.turn != Turn::Around
                        }
                        _ => false,
                    };
                    if say && !repeat && twice && self.rng.chance(0.5) {
                        let p = self.turn_words(t);
                        let n = self.pick(TWICE);
                        self.clause(format!("{p} {n}"));
                        i += 1;
                        self.said_at = leg.events[i].index();
                    } else if say && !repeat {
                        self.say_turn(t, leg);
                    } else {
                        // Distances said later run from here: a walk "forward about four
                        // metres" never hides a turn.
                        self.said_at = t.index;
                    }
                }
                Event::Pass(l) => {
                    let (base, per) = if said_here == 0 {
                        (0.05, 0.55)
                    } else {
                        (0.0, 0.35)
                    };
                    if self.chance(base, per) {
                        said_here += 1;
                        i += self.landmark_with_next(leg, i, l);
                        self.said_at = leg.events[i].index();
                    }
                }
            }
            i += 1;
        }
        None
    }

    /// Says landmark `l` (event `i` of the leg), with the turn or landmark right after it when
    /// they go together; returns how many events after it were said with it.
    fn landmark_with_next(&mut self, leg: &Leg, i: usize, l: &Landmark) -> usize {
        match leg.events.get(i + 1) {
            Some(Event::Turn(t))
                if t.index >= l.index
                    && t.index - l.index <= TURN_AT_LANDMARK
                    && !t.turn.is_slight()
                    && self.rng.chance(0.4) =>
            {
                self.turn_at(l, t);
                1
            }
            Some(Event::Pass(m)) if self.chance(0.0, 0.3) => {
                let opposite = matches!((l.side, m.side), (Some(a), Some(b)) if a != b);
                let between =
                    opposite && m.index.saturating_sub(l.index) <= 4 && self.rng.chance(0.5);
                let v = self.pick(if between { BETWEEN } else { PAST });
                let (a, b) = (self.landmark(l, true), self.landmark(m, true));
                self.clause(format!("{v} {a} and {b}"));
                self.landmarks_said += 2;
                1
            }
            _ => {
                self.pass(l);
                0
            }
        }
    }

    /// "turn left after the couch", "after passing the couch, turn left".
    fn turn_at(&mut self, l: &Landmark, t: &TurnFact) {
        let lm = self.landmark(l, true);
        self.landmarks_said += 1;
        let p = self.turn_words(t);
        let near = t.index - l.index <= 3;
        match self.rng.range_usize(0, 5) {
            0 if near => self.clause(format!("{p} at {lm}")),
            1 => {
                let after = self.pick(SOON_AFTER);
                self.open(format!("{after} {lm}"));
                self.clause(p);
            }
            2 if near => self.clause(format!("{p} just past {lm}")),
            3 if l.count > 1 => {
                let v = self.pick(PAST);
                self.clause(format!("{v} {lm} and {p} after them"));
            }
            _ => self.clause(format!("{p} after {lm}")),
        }
    }

    /// One way of saying the route passes a landmark.
    fn pass(&mut self, l: &Landmark) {
        if l.look.overhead {
            let v = self.pick(UNDER);
            let lm = self.landmark(l, true);
            self.clause(format!("{v} {lm}"));
            return;
        }
        let side = l.side.filter(|_| self.chance(0.1, 0.5));
        let again = self.landmarks_said > 0;
        self.landmarks_said += 1;
        match (self.rng.range_usize(0, 12), side) {
            (0, s) => {
                let also = again && self.rng.chance(0.3);
                let v = self.pick(if also { ALSO_PASS } else { WILL_PASS });
                let lm = self.landmark(l, false);
                let text = match s {
                    Some(s) => format!("{v} {lm} {}", self.side(s)),
                    None => format!("{v} {lm}"),
                };
                self.sentence(text);
            }
            (1, Some(s)) => {
                let v = self.pick(THERE_IS);
                let lm = self.landmark(l, false);
                let on = self.side(s);
                self.sentence(format!("{v} {lm} {on}"));
            }
            (2, Some(s)) => {
                let v = self.pick(KEEP);
                let lm = self.landmark(l, true);
                let on = self.side(s);
                self.clause(format!("{v} {lm} {on}"));
            }
            (3, Some(s)) => {
                let v = self.pick(LOOK_FOR);
                let lm = self.landmark(l, true);
                let on = self.side(s);
                self.sentence(format!("{v} {lm} {on}"));
            }
            (4, _) => {
                let v = self.pick(UNTIL);
                let lm = self.landmark(l, true);
                self.clause(format!("{v} {lm}"));
            }
            (6, Some(s)) => {
                let v = self.pick(KEEPING);
                let lm = self.landmark(l, true);
                let on = self.side(s);
                self.open(format!("{v} {lm} {on}"));
            }
            (8, Some(s)) => {
                let look = self.pick(LOOKING);
                let lm = self.landmark(l, false);
                let side = if s == Side::Left { "left" } else { "right" };
                self.sentence(format!("{look} {side}, you will see {lm}"));
            }
            (7, Some(s)) => {
                let go = self.pick(FORWARD);
                let v = self.pick(WHILE);
                let lm = self.landmark(l, true);
                let on = self.side(s);
                self.clause(format!("{go} {v} {lm} {on}"));
            }
            (5, _) if l.toward => {
                let v = self.pick(TOWARD);
                let lm = self.landmark(l, true);
                self.clause(format!("{v} {lm}"));
            }
            (_, s) => {
                let v = self.pick(PAST);
                let lm = self.landmark(l, true);
                let text = match s {
                    Some(s) => format!("{v} {lm} {}", self.side(s)),
                    None => format!("{v} {lm}"),
                };
                self.clause(text);
            }
        }
    }
}
