//! Leaving a room: which doorway, on which side, the how-manyth, where it leads.

use super::Writer;
use crate::speaker::facts::{Exit, Leg, Side, TurnFact};
use crate::speaker::phrases::*;

impl Writer<'_> {
    /// Says how the route leaves `leg` for `next`; true when it named `next`.
    pub(super) fn leave(&mut self, leg: &Leg, next: &Leg, turn: Option<TurnFact>) -> bool {
        let exit = leg.exit.as_ref();
        // Doorways walked by are said only when nothing in the room was, so their order
        // against what was said is never wrong.
        let quiet = self.said_at <= leg.first;
        self.said_at = next.first;
        if let Some(t) = &turn {
            if self.rng.chance(0.15) {
                let before = self.pick(BEFORE_ENTERING);
                let room = self.room(next);
                let p = self.turn_words(t);
                self.open(format!("{before} {room}"));
                self.clause(p);
                return true;
            }
            if self.rng.chance(0.5) {
                let p = self.turn_words(t);
                if self.rng.chance(0.6) {
                    let room = self.room(next);
                    self.clause(format!("{p} into {room}"));
                    return true;
                }
                let door = self.door(exit);
                let v = self.pick(THROUGH_DOOR);
                self.clause(format!("{p} and {v} {door}"));
                return self.name_next_room(next);
            }
            let p = self.turn_words(t);
            self.clause(p);
        }
        if !self.chance(0.35, 0.65) {
            return false;
        }
        if self.rng.chance(0.12) {
            let o = self.pick(COMING_OUT);
            let room = self.room(leg);
            self.open(format!("{o} {room}"));
            return false;
        }
        if let Some(e) = exit.filter(|_| quiet && turn.is_none() && self.chance(0.0, 0.4)) {
            self.passed_doors(e);
        } else if quiet && turn.is_none() && self.chance(0.05, 0.3) {
            // Nothing said in the room: the walk across it to the doorway.
            let walked = self.along_m[leg.last] - self.along_m[leg.first];
            if walked >= 3.0 {
                let go = self.pick(FORWARD);
                let how_far = self.distance(walked);
                self.clause(format!("{go} {how_far}"));
            }
        }
        match exit {
            Some(e) if self.chance(0.2, 0.5) => self.take_door(e, leg, next),
            _ => {
                let v = self.pick(EXIT);
                let room = self.room(leg);
                self.clause(format!("{v} {room}"));
                self.name_next_room(next)
            }
        }
    }

    /// "exit the bedroom and go through two rooms".
    pub(super) fn through_rooms(&mut self, leg: &Leg, n: usize) {
        let v = self.pick(EXIT);
        let room = self.room(leg);
        self.clause(format!("{v} {room}"));
        let through = self.pick(THROUGH_ROOMS);
        self.clause(format!("{through} {} rooms", NUMBERS[n - 1]));
    }

    /// Now and then " into the {next room}" after a doorway clause, or "this takes you into
    /// the {next room}"; true when said.
    fn name_next_room(&mut self, next: &Leg) -> bool {
        if !self.chance(0.15, 0.4) {
            return false;
        }
        let room = self.room(next);
        if self.rng.chance(0.2) {
            let takes = self.pick(TAKES_YOU);
            self.sentence(format!("{takes} {room}"));
            return true;
        }
        match self.clauses.last_mut() {
            Some(c) => {
                c.push_str(" into ");
                c.push_str(&room);
                true
            }
            None => false,
        }
    }

    /// The doorway out, by what is known of it: its side and order, where it is, where it
    /// leads; true when it named `next`.
    fn take_door(&mut self, e: &Exit, leg: &Leg, next: &Leg) -> bool {
        let lateral = e.side.filter(|s| s.is_lateral());
        if let (Some(s), Some(n)) = (lateral, e.ordinal) {
            let passed = e.passed[usize::from(s == Side::Right)];
            if n >= 2 && passed == n - 1 && self.chance(0.1, 0.3) {
                self.skip_doors(s, n);
                return self.name_next_room(next);
            }
        }
        if let (Some(s), Some(n)) = (lateral, e.ordinal) {
            if self.rng.chance(0.4) {
                let v = self.pick(THROUGH_DOOR);
                let noun = self.pick(DOOR);
                let on = self.side(s);
                let nth = self.ordinal(n);
                self.clause(format!("{v} the {nth} {noun} {on}"));
                return self.name_next_room(next);
            }
        }
        match self.rng.range_usize(0, 7) {
            0 => {
                let v = self.pick(THROUGH_DOOR);
                let door = self.door(Some(e));
                let to = self.pick(LEADING);
                let room = self.room(next);
                self.clause(format!("{v} {door} {to} {room}"));
                true
            }
            4 => {
                let v = self.pick(THROUGH_DOOR);
                let door = self.door(Some(e));
                let (here, there) = (self.room(leg), self.room(next));
                self.clause(format!("{v} {door} connecting {here} and {there}"));
                true
            }
            5 => {
                let v = self.pick(ENTER);
                let room = match (e.side, e.ordinal) {
                    (Some(s), Some(n)) if s.is_lateral() && self.rng.chance(0.5) => {
                        format!("the {} room {}", self.ordinal(n), self.side(s))
                    }
                    (Some(s), _) if s != Side::Behind && self.rng.chance(0.6) => {
                        format!("the room {}", self.side(s))
                    }
                    _ => self.pick(NEXT_ROOM).to_owned(),
                };
                self.clause(format!("{v} {room}"));
                false
            }
            1 if e.nearest || e.only => {
                let v = self.pick(THROUGH_DOOR);
                let which = if e.only {
                    self.pick(ONLY_DOOR)
                } else {
                    self.pick(NEAREST)
                };
                let noun = self.pick(DOOR);
                let which = if e.only {
                    which.to_owned()
                } else {
                    format!("the {which}")
                };
                self.clause(format!("{v} {which} {noun}"));
                self.name_next_room(next)
            }
            3 if e.across || e.next_to.is_some() => {
                let v = self.pick(THROUGH_DOOR);
                let door = self.door(Some(e));
                let place = match &e.next_to {
                    Some(l) if !e.across || self.rng.chance(0.5) => {
                        let near = self.pick(BESIDE);
                        format!("{near} {}", self.describe(l, 1, None, None, true))
                    }
                    _ => self.pick(ACROSS_ROOM).to_owned(),
                };
                self.clause(format!("{v} {door} {place}"));
                self.name_next_room(next)
            }
            2 if self.rng.chance(0.3) => {
                let v = self.pick(THRESHOLD);
                let room = self.room(next);
                self.clause(format!("{v} {room}"));
                true
            }
            _ => {
                let v = self.pick(THROUGH_DOOR);
                let door = self.door_where(e, leg);
                self.clause(format!("{v} {door}"));
                self.name_next_room(next)
            }
        }
    }

    /// "pass two doorways on your right", of the doorways walked by before the one taken.
    fn passed_doors(&mut self, e: &Exit) {
        let sides = [(e.passed[0], Side::Left), (e.passed[1], Side::Right)];
        let Some((n, s)) = sides
            .into_iter()
            .find(|(n, _)| (1..=NUMBERS.len()).contains(n))
        else {
            return;
        };
        let v = self.pick(PASSED_DOORS);
        let on = self.side(s);
        let doors = if n == 1 {
            format!("a {}", self.pick(DOOR))
        } else {
            format!("{} {}", NUMBERS[n - 1], self.pick(DOORS))
        };
        self.clause(format!("{v} {doors} {on}"));
    }

    /// "pass two doors on your left and take the third", "ignore the first doorway on your
    /// right and take the next one".
    fn skip_doors(&mut self, s: Side, n: usize) {
        let on = self.side(s);
        let take = self.pick(AND_TAKE);
        let doors = if n == 2 && self.rng.chance(0.5) {
            let ignore = self.pick(IGNORE);
            let door = self.pick(DOOR);
            format!("{ignore} the first {door} {on}")
        } else {
            let pass = self.pick(PASS_BY);
            let doors = self.pick(DOORS);
            let count = if n == 2 { "one" } else { NUMBERS[n - 2] };
            let doors = if n == 2 { self.pick(DOOR) } else { doors };
            format!("{pass} {count} {doors} {on}")
        };
        let which = if n == 2 && self.rng.chance(0.4) {
            self.pick(NEXT_ONE).to_owned()
        } else {
            self.ordinal(n).to_owned()
        };
        self.clause(format!("{doors} {take} {which}"));
    }

    /// The doorway with where it is: "the second door on your left", "the doorway ahead",
    /// "the door at the end of the hallway".
    fn door_where(&mut self, e: &Exit, leg: &Leg) -> String {
        if let (Some(s), Some(n)) = (e.side, e.ordinal) {
            if s.is_lateral() && self.chance(0.2, 0.5) {
                let noun = self.pick(DOOR);
                let on = self.side(s);
                let nth = self.ordinal(n);
                return format!("the {nth} {noun} {on}");
            }
        }
        let door = self.door(Some(e));
        match e.side {
            Some(s) if s.is_lateral() => {
                let on = self.side(s);
                format!("{door} {on}")
            }
            _ if e.at_end && self.chance(0.3, 0.4) => {
                let end = self.pick(AT_END);
                let room = self.pick(room_names(leg.room));
                format!("{door} {end} {room}")
            }
            Some(Side::Ahead) => {
                let ahead = self.pick(AHEAD);
                format!("{door} {ahead}")
            }
            _ => door,
        }
    }
}
