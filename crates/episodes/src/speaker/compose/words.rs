//! Names of things as the writer says them: objects with their size and colour words, what
//! they relate to, rooms, sides, doorways and distances.

use super::Writer;
use crate::speaker::facts::{Exit, Held, Landmark, Leg, Relation, Side, Spot};
use crate::speaker::look::Look;
use crate::speaker::phrases::*;
use sasra_scene::{Class, RoomType};

impl Writer<'_> {
    /// "the large bedroom", "the hall".
    pub(super) fn room(&mut self, leg: &Leg) -> String {
        let mut out = String::from("the ");
        let sizes: Vec<&str> = leg
            .room_words
            .iter()
            .copied()
            .filter(|w| !RANKS.contains(w))
            .collect();
        if !sizes.is_empty() && self.chance(0.05, 0.3) {
            out.push_str(self.pick(&sizes));
            out.push(' ');
        }
        let small_kitchen = leg.room == RoomType::Kitchen && leg.room_words.contains(&"small");
        if small_kitchen && self.rng.chance(0.3) {
            out.push_str(KITCHENETTE);
        } else {
            out.push_str(self.pick(room_names(leg.room)));
        }
        out
    }

    pub(super) fn side(&mut self, s: Side) -> &'static str {
        let clock = self.rng.chance(0.04);
        match s {
            Side::Left if clock => self.pick(CLOCK_LEFT),
            Side::Right if clock => self.pick(CLOCK_RIGHT),
            Side::Ahead if clock => self.pick(CLOCK_AHEAD),
            Side::Left => self.pick(ON_LEFT),
            Side::Right => self.pick(ON_RIGHT),
            Side::Ahead => self.pick(AHEAD),
            Side::Behind => self.pick(BEHIND_YOU),
        }
    }

    /// A count as a word or now and then a figure.
    fn number(&mut self, n: usize) -> &'static str {
        if self.rng.chance(0.3) {
            DIGITS[n - 1]
        } else {
            NUMBERS[n - 1]
        }
    }

    /// The object's noun with a size and a colour word now and then ("large brown couch",
    /// "two chairs", "a pair of lamps").
    pub(super) fn noun(&mut self, look: &Look, count: usize) -> String {
        self.noun_phrase(look, count).text
    }

    fn noun_phrase(&mut self, look: &Look, count: usize) -> Noun {
        let name = self.rng.choose(look.names).copied();
        let (one, many) = name.map_or(("goal", ""), |n| (n.one, n.many));
        let counted = (2..=NUMBERS.len()).contains(&count) && !many.is_empty();
        let mut words: Vec<&str> = Vec::new();
        let mut quantified = false;
        if counted {
            words.push(match count {
                2 if self.rng.chance(0.3) => {
                    quantified = true;
                    self.pick(PAIR)
                }
                3.. if self.rng.chance(0.4) => {
                    quantified = true;
                    self.pick(SEVERAL)
                }
                _ => self.number(count),
            });
        }
        if !look.size.is_empty() && self.chance(0.1, 0.5) {
            words.push(self.pick(&look.size));
        }
        if !look.colour.is_empty() && self.chance(0.15, 0.6) {
            words.push(self.pick(look.colour));
            if self.rng.chance(0.06) {
                words.push("colored");
            }
        }
        words.push(if counted { many } else { one });
        Noun {
            text: words.join(" "),
            counted,
            quantified,
        }
    }

    /// "the large brown couch with the red pillows", or with "a" when `definite` is false.
    pub(super) fn describe(
        &mut self,
        look: &Look,
        count: usize,
        spot: Option<Spot>,
        rel: Option<&Relation>,
        definite: bool,
    ) -> String {
        let noun = self.noun_phrase(look, count);
        let mut out = match (noun.quantified, noun.counted, definite) {
            // "a pair of chairs", "several pictures"
            (true, _, _) => noun.text,
            (_, true, false) => noun.text,
            (_, _, true) => format!("the {}", noun.text),
            (_, false, false) => format!("{} {}", article(&noun.text), noun.text),
        };
        if let Some(r) = rel.filter(|_| self.chance(0.1, 0.6)) {
            out.push(' ');
            out.push_str(&self.relation(r));
        } else if let Some(s) = spot.filter(|_| self.chance(0.05, 0.4)) {
            out.push(' ');
            out.push_str(self.pick(match s {
                Spot::Corner => IN_CORNER,
                Spot::Middle => IN_MIDDLE,
                Spot::ByWindow => BY_WINDOW,
                Spot::AgainstWall => AGAINST_WALL,
            }));
        } else if look.on_wall && self.chance(0.0, 0.3) {
            out.push(' ');
            out.push_str(self.pick(ON_WALL));
        }
        out
    }

    fn relation(&mut self, r: &Relation) -> String {
        match r {
            Relation::On(other) => format!("{} the {}", self.pick(ON_TOP), self.noun(other, 1)),
            Relation::Above(other) => format!("{} the {}", self.pick(ABOVE), self.noun(other, 1)),
            Relation::With(other, n) => {
                let with = self.pick(if other.class == Class::CHAIR {
                    WITH_AROUND
                } else {
                    WITH
                });
                let other = self.noun_phrase(other, *n);
                if other.counted {
                    format!("{with} {}", other.text)
                } else {
                    format!("{with} the {}", other.text)
                }
            }
            Relation::Flanked(stand) => {
                let by = self.pick(FLANKED);
                let stands = self.noun_phrase(stand, 2);
                if stands.counted {
                    format!("{by} {}", stands.text)
                } else {
                    let one = self.noun(stand, 1);
                    let each = self.pick(EACH_SIDE);
                    format!("with {} {one} on {each}", article(&one))
                }
            }
            Relation::Covered(colour) => {
                let c = self.pick(colour);
                let cover = self.pick(COVERS);
                format!("with {} {c} {cover}", article(c))
            }
            Relation::Shaded(colour) => {
                let c = self.pick(colour);
                let shade = self.pick(SHADES);
                format!("with {} {c} {shade}", article(c))
            }
            Relation::Below(other) => format!("{} the {}", self.pick(BELOW), self.noun(other, 1)),
            Relation::Beside(other) => format!("{} the {}", self.pick(BESIDE), self.noun(other, 1)),
            Relation::Holding(h) => self
                .pick(match h {
                    Held::Items => HOLDING_ITEMS,
                    Held::Books => HOLDING_BOOKS,
                    Held::Clothes => HOLDING_CLOTHES,
                })
                .to_owned(),
        }
    }

    pub(super) fn landmark(&mut self, l: &Landmark, definite: bool) -> String {
        self.describe(&l.look, l.count, l.spot, l.rel.as_ref(), definite)
    }

    /// "about three meters", "about 10 feet", "a few steps".
    pub(super) fn distance(&mut self, m: f32) -> String {
        let n = m.round() as usize;
        let about = self.pick(ABOUT);
        let feet = ((m * 3.28 / 5.0).round() * 5.0) as usize;
        let in_feet = FEET.iter().find(|(f, _)| *f == feet).map(|(_, w)| *w);
        match in_feet {
            _ if n < 2 => self.pick(FEW_STEPS).to_owned(),
            Some(words) if self.rng.chance(0.25) => format!("{about} {} feet", self.pick(words)),
            _ if n <= NUMBERS.len() => format!("{about} {} {}", self.number(n), self.pick(METERS)),
            _ => format!("more than ten {}", self.pick(METERS)),
        }
    }

    /// "the open door", "the doorway".
    pub(super) fn door(&mut self, exit: Option<&Exit>) -> String {
        if exit.is_some_and(|e| e.open_door) && self.chance(0.1, 0.3) {
            "the open door".to_owned()
        } else {
            format!("the {}", self.pick(DOOR))
        }
    }

    /// "second", now and then "2nd".
    pub(super) fn ordinal(&mut self, n: usize) -> &'static str {
        if self.rng.chance(0.15) {
            ORDINAL_DIGITS[n - 1]
        } else {
            ORDINALS[n - 1]
        }
    }
}

/// A noun as said: its words, whether it is counted ("two chairs") and whether by a
/// quantifier that takes no article ("a pair of chairs").
struct Noun {
    text: String,
    counted: bool,
    quantified: bool,
}

/// "a" or "an" before `word`.
fn article(word: &str) -> &'static str {
    match word.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    }
}
