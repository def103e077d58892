//! The end of the route: where to stop, and now and then what else is there.

use super::Writer;
use crate::speaker::facts::{Goal, Leg, Side};
use crate::speaker::phrases::*;

impl Writer<'_> {
    /// Says where to stop; `room_named` says whether the goal's room was named on the way.
    pub(super) fn stop(&mut self, g: &Goal, leg: &Leg, room_named: bool) {
        if self.chance(0.0, 0.12) {
            let a = self.pick(ALMOST).to_owned();
            self.sentence(a);
        }
        // The goal is described more fully than what is passed on the way.
        let detail = self.detail;
        self.detail = (detail + 0.35).min(1.0);
        let mut goal = self.describe(&g.look, 1, g.spot, g.rel.as_ref(), true);
        self.detail = detail;
        if !room_named || self.chance(0.0, 0.2) {
            let room = self.room(leg);
            goal = format!("{goal} in {room}");
        }
        let text = self.stop_clause(g, &goal);
        self.clause(text);
        self.flush();
        if let Some((look, side)) = g.beside.first().filter(|_| self.chance(0.0, 0.35)) {
            let thing = self.describe(look, 1, None, None, true);
            let on = self.side(*side);
            self.sentence(format!("{thing} will be {on}"));
        } else if let Some(look) = g.behind.as_ref().filter(|_| self.chance(0.0, 0.25)) {
            let thing = self.describe(look, 1, None, None, true);
            if self.rng.chance(0.5) {
                let back = self.pick(BEHIND_YOU);
                self.sentence(format!("{thing} will be {back}"));
            } else {
                let back = self.pick(BACK_TO);
                self.sentence(format!("you will be standing {back} {thing}"));
            }
        }
        if self.chance(0.05, 0.2) {
            let a = self.pick(AFTER_STOP).to_owned();
            self.sentence(a);
        }
    }

    /// One way of saying where to stop, of those true of this goal.
    fn stop_clause(&mut self, g: &Goal, goal: &str) -> String {
        let stop = self.pick(STOP);
        if (1..ORDINALS.len()).contains(&g.passed_alike) && self.rng.chance(0.5) {
            return self.stop_at_nth(g, stop);
        }
        let lateral = g.side.filter(|s| s.is_lateral());
        match self.rng.range_usize(0, 12) {
            0 if g.side == Some(Side::Ahead) => format!("{stop} {} {goal}", self.pick(IN_FRONT)),
            1 => format!("{stop} {} {goal}", self.pick(STOP_ON_ARRIVAL)),
            2 => format!("{} {goal} and {stop}", self.pick(GO_TO)),
            3 => format!("{} {} {goal}", self.pick(DESTINATION), self.pick(NEAR)),
            4 => match lateral {
                Some(s) => format!("{stop} with {goal} {}", self.side(s)),
                None => format!("{stop} {} {goal}", self.pick(NEAR)),
            },
            5 => match lateral {
                Some(s) => format!("{stop} when {goal} is {}", self.side(s)),
                None => format!("{stop} {} {goal}", self.pick(NEAR)),
            },
            6 if g.between.is_some() => {
                let other = g
                    .between
                    .as_ref()
                    .map(|l| self.noun(l, 1))
                    .unwrap_or_default();
                format!("{stop} between {goal} and the {other}")
            }
            7 if g.foot_of_bed => format!("{stop} at the foot of {goal}"),
            7 if g.head_of_bed => format!("{stop} {}", self.pick(HEAD_OF_BED)),
            8 if g.middle => format!(
                "{stop} in the middle of the room {} {goal}",
                self.pick(NEAR)
            ),
            9 => format!("{} {goal} and {stop} there", self.pick(GO_TO)),
            _ => format!("{stop} {} {goal}", self.pick(NEAR)),
        }
    }

    /// "stop by the second picture", "pass two pictures and wait at the third": the goal
    /// told apart from the others of its kind the route passes first.
    fn stop_at_nth(&mut self, g: &Goal, stop: &str) -> String {
        let n = g.passed_alike;
        let name = self.rng.choose(g.look.names).copied();
        let (one, many) = name.map_or(("goal", ""), |x| (x.one, x.many));
        let nth = self.ordinal(n + 1);
        let near = self.pick(NEAR);
        match self.rng.range_usize(0, 3) {
            0 if !many.is_empty() && n >= 2 => {
                let pass = self.pick(PAST);
                format!(
                    "{pass} {} {many} and {stop} {near} the {nth}",
                    NUMBERS[n - 1]
                )
            }
            1 if n == 1 => {
                let pass = self.pick(PAST);
                let other = self.pick(OTHER_ONE);
                format!("{pass} the first {one} and {stop} {near} the {other}")
            }
            _ => format!("{stop} {near} the {nth} {one}"),
        }
    }
}
