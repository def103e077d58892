//! Facts to words: the route told room by room in route order, each part drawn from its table
//! of phrasings. How much is said (which turns and landmarks, their colours and sizes, their
//! sides, which doorway, distances) follows a detail level drawn once per instruction, so
//! some instructions are a terse line and some a paragraph, as people's are.
//!
//! [`legs`] says the start and each room, [`doors`] the way out of it, [`stop`] the end,
//! [`words`] the names of things.

mod doors;
mod legs;
mod stop;
mod words;

use super::facts::Facts;
use super::phrases::{FINALLY, FORWARD, NEXT, THEN};
use super::turn::Turn;
use sasra_scene::Rng;
use std::collections::BTreeSet;

/// Detail levels an instruction is drafted at.
const DETAIL: [f64; 6] = [0.0, 0.15, 0.35, 0.55, 0.8, 1.0];
/// Drafts per detail level.
const DRAFTS_PER_LEVEL: usize = 3;
/// Drafts this many words further from the drawn length than the nearest still compete on
/// the words they add.
const LENGTH_SLACK_WORDS: f64 = 2.0;
/// How many clauses a sentence joins, and how often each count is drawn.
const CLAUSES_PER_SENTENCE: [f64; 3] = [0.3, 0.45, 0.25];
/// The length instructions are drawn at: a gamma distribution (a sum of `LENGTH_SHAPE`
/// exponentials) with R2R's mean of 26.6 words and a spread close to its 11.5.
const LENGTH_SHAPE: usize = 4;
const LENGTH_MEAN_WORDS: f64 = 24.0;

/// Writes one instruction from the facts: drafts at every detail level, and keeps one whose
/// length is near a length drawn like R2R's, so a simple route gets a short line or a long
/// one, as people write them, and a long route its needed words. Of the drafts near that
/// length it keeps the one with the most words not in `said` (the path's other
/// instructions), so one path's instructions differ in wording. Every draft is true; only
/// how much is said, and how, differs.
pub(super) fn instruction(f: &Facts, said: &BTreeSet<String>, rng: &mut Rng) -> String {
    let target = drawn_length(rng);
    let drafts: Vec<(f64, String)> = DETAIL
        .iter()
        .flat_map(|d| [*d; DRAFTS_PER_LEVEL])
        .map(|detail| {
            let text = draft(f, detail, rng);
            (
                (text.split_whitespace().count() as f64 - target).abs(),
                text,
            )
        })
        .collect();
    let nearest = drafts.iter().map(|d| d.0).fold(f64::INFINITY, f64::min);
    // The share of a draft's words that are new, so longer drafts gain nothing by length.
    let novelty = |t: &str| {
        let lower = t.to_lowercase();
        let all: BTreeSet<&str> = words(&lower).collect();
        all.iter().filter(|w| !said.contains(**w)).count() as f64 / all.len().max(1) as f64
    };
    drafts
        .into_iter()
        .filter(|(miss, _)| *miss <= nearest + LENGTH_SLACK_WORDS)
        .map(|(miss, t)| (novelty(&t), miss, t))
        .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)))
        .map(|(_, _, t)| t)
        .unwrap_or_default()
}

/// The distinct lower-case words of `text`, as a set of the path's words counts them.
pub(super) fn words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !c.is_alphanumeric() && c != '-' && c != '\'')
        .filter(|w| !w.is_empty())
}

/// A length in words, gamma-distributed with mean [`LENGTH_MEAN_WORDS`].
fn drawn_length(rng: &mut Rng) -> f64 {
    let scale = LENGTH_MEAN_WORDS / LENGTH_SHAPE as f64;
    (0..LENGTH_SHAPE)
        .map(|_| -(1.0 - rng.next_f64()).ln() * scale)
        .sum()
}

/// One instruction written at `detail`.
fn draft(f: &Facts, detail: f64, rng: &mut Rng) -> String {
    let mut w = Writer {
        rng,
        along_m: &f.along_m,
        said_at: 0,
        detail,
        sentences: Vec::new(),
        clauses: Vec::new(),
        opener: None,
        room_for: 2,
        last_turn: None,
        landmarks_said: 0,
    };
    w.route(f);
    w.flush();
    w.sentences.join(" ")
}

struct Writer<'r> {
    rng: &'r mut Rng,
    /// Route length from the start to each location (m).
    along_m: &'r [f32],
    /// The route location of the last thing said.
    said_at: usize,
    /// 0 says the least, 1 the most.
    detail: f64,
    sentences: Vec<String>,
    /// The sentence being written.
    clauses: Vec<String>,
    /// Opens the sentence being written ("once you are in the kitchen").
    opener: Option<String>,
    /// Clauses the sentence being written takes.
    room_for: usize,
    /// The last turn said, and whether anything was said since.
    last_turn: Option<(Turn, bool)>,
    landmarks_said: usize,
}

impl Writer<'_> {
    /// True with probability `base + per_detail * detail`.
    fn chance(&mut self, base: f64, per_detail: f64) -> bool {
        self.rng
            .chance((base + per_detail * self.detail).clamp(0.0, 1.0))
    }

    fn pick<'a>(&mut self, options: &[&'a str]) -> &'a str {
        self.rng.choose(options).copied().unwrap_or("")
    }

    /// Adds a clause to the sentence being written, ending it when it is full.
    fn clause(&mut self, c: String) {
        self.clauses.push(c);
        self.said_something();
        if self.clauses.len() >= self.room_for {
            self.flush();
        }
    }

    fn said_something(&mut self) {
        if let Some((_, since)) = &mut self.last_turn {
            *since = true;
        }
    }

    /// Ends the sentence being written.
    fn flush(&mut self) {
        if self.clauses.is_empty() {
            if self.opener.is_none() {
                return;
            }
            // An opener ("keeping the couch on your left") needs something to open.
            let go = self.pick(FORWARD).to_owned();
            self.clauses.push(go);
        }
        if self.opener.is_none() && !self.sentences.is_empty() && self.chance(0.0, 0.15) {
            self.opener = Some(self.pick(NEXT).to_owned());
        }
        let mut text = self.opener.take().map_or(String::new(), |o| o + ", ");
        let n = self.clauses.len();
        for (i, c) in std::mem::take(&mut self.clauses).into_iter().enumerate() {
            if i > 0 {
                let sep = if i + 1 == n { self.pick(THEN) } else { ", " };
                text.push_str(sep);
            }
            text.push_str(&c);
        }
        self.sentences.push(capitalised(text));
        self.room_for = self
            .rng
            .weighted(&CLAUSES_PER_SENTENCE)
            .map_or(2, |k| k + 1);
    }

    /// A sentence of its own, after the opener if one waits.
    fn sentence(&mut self, text: String) {
        self.said_something();
        if self.clauses.is_empty() {
            if let Some(o) = self.opener.take() {
                self.sentences.push(capitalised(format!("{o}, {text}")));
                return;
            }
        }
        self.flush();
        self.sentences.push(capitalised(text));
    }

    /// Opens the next sentence with `o` ("once you are in the kitchen, ..."), after an opener
    /// that waits ("first, once you are in ...").
    fn open(&mut self, o: String) {
        if self.clauses.is_empty() {
            if let Some(before) = self.opener.take() {
                self.opener = Some(format!("{before}, {o}"));
                return;
            }
        }
        self.flush();
        self.opener = Some(o);
    }

    /// Opens the last sentence now and then ("finally, ...").
    fn finally(&mut self) {
        if !self.sentences.is_empty()
            && self.clauses.is_empty()
            && self.opener.is_none()
            && self.chance(0.0, 0.2)
        {
            let f = self.pick(FINALLY).to_owned();
            self.open(f);
        }
    }

    /// The whole route: its start, each room in turn, and the stop.
    fn route(&mut self, f: &Facts) {
        self.start(f);
        let last = f.legs.len() - 1;
        let middle = crossed_rooms(f);
        // A terse instruction may count the rooms between instead of telling them.
        let count_them = (2..=4).contains(&middle) && self.chance(0.3, -0.3);
        let mut named_on_entry = false;
        for (k, leg) in f.legs.iter().enumerate() {
            if count_them && k > 0 && k < last {
                continue;
            }
            if count_them && k == 0 {
                self.events(leg, false);
                self.through_rooms(leg, middle);
                continue;
            }
            let named = if k == 0 {
                self.start_room(f, leg);
                // A route that never leaves its room names it at the stop.
                k != last
            } else {
                self.arrive(f, leg, named_on_entry, k == last)
            };
            let deferred = self.events(leg, k == last);
            if k == last {
                self.finally();
                self.stop(&f.goal, leg, named);
            } else {
                named_on_entry = self.leave(leg, &f.legs[k + 1], deferred);
            }
        }
    }
}

/// How many rooms the route goes through between its first and last, when it enters none of
/// them twice; 0 otherwise.
fn crossed_rooms(f: &Facts) -> usize {
    let middle = &f.legs[1..f.legs.len().saturating_sub(1).max(1)];
    let mut rooms: Vec<usize> = middle.iter().map(|l| l.id()).collect();
    rooms.sort_unstable();
    rooms.dedup();
    if rooms.len() == middle.len() {
        middle.len()
    } else {
        0
    }
}

/// The text with its first letter upper case and a full stop.
fn capitalised(text: String) -> String {
    let mut out = match text.get(..1) {
        Some(first) => first.to_uppercase() + &text[1..],
        None => text,
    };
    out.push('.');
    out
}
