//! The timer control: does an agent stop because it got somewhere, or after a number of
//! steps? An agent that navigates stops later on longer paths, so the step at which it calls
//! STOP grows with the reference path's length; one that counts steps does not, and its
//! correlation is near zero (or undefined, when every STOP comes at the same step).
//!
//! For every learned agent and Forward-Only (a timer by construction: random turns, then a
//! fixed number of forward steps), on each split: Spearman's and Pearson's correlation between
//! `steps_taken` (STOP included) and the reference path length over the (seed, episode) pairs
//! whose episode ended by STOP (not by the step limit), each with a 95% bootstrap interval
//! that resamples seeds and episodes as every other figure does; and SR per tercile of
//! reference path length, the terciles cut once per split on its episodes, the same for every
//! agent.

use super::{seeds_phrase, Report, Results, VAL_SEEN, VAL_UNSEEN};
use crate::plan::{agents, Agent};
use crate::stats::{bootstrap, bootstrap_grid, pearson, spearman, Estimate, RESAMPLES};
use serde::Serialize;
use std::collections::BTreeMap;

/// What the reference path length is, as the outputs say it.
pub const REFERENCE: &str =
    "the length of the episode's `reference_path`: the polyline through its nodes, start to goal, metres";

/// Habitat's index of STOP, the last action of an episode that ended by STOP.
const STOP: u8 = 0;

const TERCILES: [&str; 3] = ["short", "middle", "long"];

/// The length (m) of a reference path given as its nodes, start to goal: [`REFERENCE`].
///
/// ```
/// let m = sasra_experiments::report::reference_path_m(&[[0.0, 0.0, 0.0], [3.0, 0.0, 4.0], [3.0, 1.0, 4.0]]);
/// assert_eq!(m, 6.0);
/// ```
pub fn reference_path_m(points: &[[f64; 3]]) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let d: f64 = (0..3).map(|i| (w[1][i] - w[0][i]).powi(2)).sum();
            d.sqrt()
        })
        .sum()
}

/// The timer control of every split that has reference path lengths.
#[derive(Clone, Debug, Serialize)]
pub struct TimerControl {
    /// What the reference path length is ([`REFERENCE`]).
    pub reference: &'static str,
    pub splits: Vec<TimerSplit>,
    /// Splits evaluated without reference path lengths, so without this control.
    pub splits_without_lengths: Vec<&'static str>,
}

/// The timer control on one split.
#[derive(Clone, Debug, Serialize)]
pub struct TimerSplit {
    pub split: &'static str,
    pub episodes: usize,
    /// The experiment's seeds; each row says how many its agent has.
    pub seeds: usize,
    /// Short, middle and long: the split's episodes sorted by reference path length (ties by
    /// id) and cut by rank into three groups as equal as can be (rank r of n goes to
    /// `3r / n`).
    pub terciles: Vec<Tercile>,
    pub agents: Vec<TimerRow>,
}

/// One tercile of reference path length.
#[derive(Clone, Debug, Serialize)]
pub struct Tercile {
    pub name: &'static str,
    pub episodes: usize,
    /// Its shortest and longest reference path (m); none when it holds no episode.
    pub range_m: Option<[f64; 2]>,
}

/// One agent on one split.
#[derive(Clone, Debug, Serialize)]
pub struct TimerRow {
    pub agent: String,
    pub seeds: usize,
    /// Episodes per seed.
    pub episodes: usize,
    /// (seed, episode) pairs that ended by STOP, of `seeds * episodes`: the correlations are
    /// over these.
    pub stopped: usize,
    pub spearman: Estimate,
    pub pearson: Estimate,
    /// SR on the episodes of each tercile, short to long, over every (seed, episode).
    pub sr_by_tercile: Vec<Estimate>,
}

impl Results {
    pub(super) fn timer_control(&self) -> Result<TimerControl, String> {
        let mut splits = Vec::new();
        let mut splits_without_lengths = Vec::new();
        for split in [VAL_SEEN, VAL_UNSEEN] {
            match self.reference_path_m.get(split) {
                Some(lengths) => splits.push(self.timer_split(split, lengths)?),
                None => splits_without_lengths.push(split),
            }
        }
        Ok(TimerControl {
            reference: REFERENCE,
            splits,
            splits_without_lengths,
        })
    }

    fn timer_split(
        &self,
        split: &'static str,
        lengths: &BTreeMap<u64, f64>,
    ) -> Result<TimerSplit, String> {
        let ids: Vec<u64> = self
            .evals
            .get(&(Agent::Forward, split))
            .and_then(|per_seed| per_seed.first())
            .ok_or_else(|| format!("no evaluation of forward on {split}"))?
            .iter()
            .map(|e| e.episode_id)
            .collect();
        // check() saw to it that every evaluated episode has a length.
        let lengths: Vec<f64> = ids.iter().map(|id| lengths[id]).collect();
        let (tercile_of, terciles) = terciles(&lengths);
        let mut rows = Vec::new();
        for agent in agents()
            .into_iter()
            .filter(|a| matches!(a, Agent::Forward | Agent::Learned { .. }))
        {
            rows.push(self.timer_row(agent, split, &lengths, &tercile_of)?);
        }
        Ok(TimerSplit {
            split,
            episodes: ids.len(),
            seeds: self.seeds.len(),
            terciles,
            agents: rows,
        })
    }

    fn timer_row(
        &self,
        agent: Agent,
        split: &'static str,
        lengths: &[f64],
        tercile_of: &[usize],
    ) -> Result<TimerRow, String> {
        let per_seed = self
            .evals
            .get(&(agent, split))
            .ok_or_else(|| format!("no evaluation of {} on {split}", agent.key()))?;
        let steps: Vec<Vec<Option<f64>>> = per_seed
            .iter()
            .map(|eps| {
                eps.iter()
                    .map(|e| (e.actions.last() == Some(&STOP)).then_some(e.metrics.steps_taken))
                    .collect()
            })
            .collect();
        let success: Vec<Vec<f64>> = per_seed
            .iter()
            .map(|eps| eps.iter().map(|e| e.metrics.success).collect())
            .collect();
        let stopped = steps.iter().flatten().filter(|s| s.is_some()).count();
        let stops = Stops {
            steps: &steps,
            lengths,
        };
        Ok(TimerRow {
            agent: agent.key(),
            seeds: steps.len(),
            episodes: lengths.len(),
            stopped,
            spearman: stops.correlation(spearman, 80),
            pearson: stops.correlation(pearson, 81),
            sr_by_tercile: (0..TERCILES.len())
                .map(|t| sr_in(&success, tercile_of, t))
                .collect(),
        })
    }
}

/// The step of each (seed, episode) that ended by STOP, and each episode's reference path
/// length.
struct Stops<'a> {
    steps: &'a [Vec<Option<f64>>],
    lengths: &'a [f64],
}

impl Stops<'_> {
    /// (steps, length) of the drawn cells that ended by STOP.
    fn pairs(&self, seeds: &[usize], episodes: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let mut out = (Vec::new(), Vec::new());
        for &s in seeds {
            for &e in episodes {
                if let Some(step) = self.steps[s][e] {
                    out.0.push(step);
                    out.1.push(self.lengths[e]);
                }
            }
        }
        out
    }

    fn correlation(&self, r: fn(&[f64], &[f64]) -> Option<f64>, rng_seed: u64) -> Estimate {
        let all = |n: usize| (0..n).collect::<Vec<usize>>();
        let (seeds, episodes) = (self.steps.len(), self.lengths.len());
        let (x, y) = self.pairs(&all(seeds), &all(episodes));
        if x.len() < 3 {
            return Estimate::undefined(format!(
                "{} episodes ended by STOP, fewer than 3",
                x.len()
            ));
        }
        if x.iter().all(|v| *v == x[0]) {
            return Estimate::undefined(format!(
                "every episode that ended by STOP did so at step {}, as a timer would",
                x[0]
            ));
        }
        if y.iter().all(|v| *v == y[0]) {
            return Estimate::undefined(
                "every episode that ended by STOP has the same reference path length",
            );
        }
        bootstrap_grid(
            seeds,
            episodes,
            RESAMPLES,
            rng_seed,
            "undefined (fewer than 3 STOPs, or steps or lengths that do not vary)",
            |s, e| {
                let (x, y) = self.pairs(s, e);
                r(&x, &y)
            },
        )
    }
}

/// Each episode's tercile (by rank of length, ties by index) and the terciles.
fn terciles(lengths: &[f64]) -> (Vec<usize>, Vec<Tercile>) {
    let n = lengths.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| lengths[i].total_cmp(&lengths[j]).then(i.cmp(&j)));
    let mut tercile_of = vec![0; n];
    for (rank, &e) in order.iter().enumerate() {
        tercile_of[e] = TERCILES.len() * rank / n;
    }
    let terciles = TERCILES
        .iter()
        .enumerate()
        .map(|(t, name)| {
            let inside: Vec<f64> = (0..n)
                .filter(|&e| tercile_of[e] == t)
                .map(|e| lengths[e])
                .collect();
            let range_m = (!inside.is_empty()).then(|| {
                let lo = inside.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                [lo, hi]
            });
            Tercile {
                name,
                episodes: inside.len(),
                range_m,
            }
        })
        .collect();
    (tercile_of, terciles)
}

/// SR over every seed of the episodes in tercile `t`.
fn sr_in(success: &[Vec<f64>], tercile_of: &[usize], t: usize) -> Estimate {
    let sub: Vec<Vec<f64>> = success
        .iter()
        .map(|row| {
            row.iter()
                .zip(tercile_of)
                .filter(|(_, k)| **k == t)
                .map(|(v, _)| *v)
                .collect()
        })
        .collect();
    if sub.first().is_none_or(Vec::is_empty) {
        return Estimate::undefined("no episode in this tercile");
    }
    Estimate::of(bootstrap(&sub, RESAMPLES, 82 + t as u64))
}

fn estimate_cell(e: &Estimate, signed: bool) -> String {
    match e {
        Estimate::Defined {
            mean,
            lo,
            hi,
            resamples_undefined,
        } => {
            let mut s = if signed {
                format!("{mean:+.3} [{lo:+.3}, {hi:+.3}]")
            } else {
                format!("{mean:.3} [{lo:.3}, {hi:.3}]")
            };
            if *resamples_undefined > 0 {
                s += &format!(" ({resamples_undefined} resamples undefined)");
            }
            s
        }
        Estimate::Undefined { undefined } => format!("undefined: {undefined}"),
    }
}

impl TimerControl {
    /// The "Timer control" section of comparisons.md.
    pub fn md(&self) -> String {
        let mut s = format!(
            "## Timer control (not in the paper)\n\n\
             Does an agent stop because it got somewhere, or after a number of steps? Spearman's and Pearson's \
             correlation between the step at which an episode ended (`steps_taken`, STOP included) and the \
             reference path length ({REFERENCE}), over the (seed, episode) pairs that ended by STOP (not by \
             the step limit; `ended by STOP` says how many), with 95% bootstrap intervals resampling seeds and \
             episodes ({RESAMPLES} resamples; a resample on which a correlation is undefined is left out and \
             counted). An agent that stops after a fixed number of steps has a correlation near 0, or none \
             when every STOP comes at the same step; one that navigates has a clearly positive one. \
             Forward-Only is a timer by construction (random turns, then a fixed number of forward steps). \
             SR per tercile of reference path length: the split's episodes sorted by length (ties by id) \
             and cut by rank into three groups, the same cuts for every agent.\n\n"
        );
        for split in &self.splits {
            s += &split.md();
        }
        for split in &self.splits_without_lengths {
            s +=
                &format!("{split}: no reference path lengths were given, so no timer control.\n\n");
        }
        s
    }
}

impl TimerSplit {
    fn md(&self) -> String {
        let cuts: Vec<String> = self
            .terciles
            .iter()
            .map(|t| match t.range_m {
                Some([lo, hi]) => format!("{} {lo:.2}-{hi:.2} m ({} episodes)", t.name, t.episodes),
                None => format!("{} (no episode)", t.name),
            })
            .collect();
        let mut s = format!(
            "### {}: {} episodes, {}\n\nTerciles: {}.\n\n\
             | agent | seeds | ended by STOP | Spearman | Pearson | SR short | SR middle | SR long |\n\
             |---|---|---|---|---|---|---|---|\n",
            self.split,
            self.episodes,
            seeds_phrase(self.seeds),
            cuts.join("; ")
        );
        for r in &self.agents {
            s += &format!(
                "| {} | {} | {} of {} | {} | {} | ",
                r.agent,
                r.seeds,
                r.stopped,
                r.seeds * r.episodes,
                estimate_cell(&r.spearman, true),
                estimate_cell(&r.pearson, true)
            );
            for e in &r.sr_by_tercile {
                s += &format!("{} | ", estimate_cell(e, false));
            }
            s += "\n";
        }
        s + "\n"
    }
}

impl Report {
    /// The timer control as CSV: one line per (split, agent, statistic); an undefined
    /// statistic has empty numbers and says why.
    pub fn timer_control_csv(&self) -> String {
        let mut s = String::from(
            "split,agent,seeds,episodes,stopped,statistic,from_m,to_m,mean,lo,hi,resamples_undefined,undefined\n",
        );
        for split in &self.timer_control.splits {
            for r in &split.agents {
                let mut line = |statistic: &str, range: Option<[f64; 2]>, e: &Estimate| {
                    let range = range.map_or(",".into(), |[lo, hi]| format!("{lo},{hi}"));
                    let values = match e {
                        Estimate::Defined {
                            mean,
                            lo,
                            hi,
                            resamples_undefined,
                        } => format!("{mean},{lo},{hi},{resamples_undefined},"),
                        Estimate::Undefined { undefined } => {
                            format!(",,,,\"{}\"", undefined.replace('"', "'"))
                        }
                    };
                    s += &format!(
                        "{},{},{},{},{},{statistic},{range},{values}\n",
                        split.split, r.agent, r.seeds, r.episodes, r.stopped
                    );
                };
                line("spearman", None, &r.spearman);
                line("pearson", None, &r.pearson);
                for (t, e) in split.terciles.iter().zip(&r.sr_by_tercile) {
                    line(&format!("sr_{}", t.name), t.range_m, e);
                }
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terciles_cut_by_rank_and_ties_by_id() {
        let (of, t) = terciles(&[9.0, 1.0, 5.0, 5.0, 2.0, 7.0]);
        // Sorted: 1 (e1), 2 (e4), 5 (e2), 5 (e3), 7 (e5), 9 (e0).
        assert_eq!(of, vec![2, 0, 1, 1, 0, 2]);
        assert_eq!(t[0].range_m, Some([1.0, 2.0]));
        assert_eq!(t[1].range_m, Some([5.0, 5.0]));
        assert_eq!(t[2].episodes, 2);
        let (of, t) = terciles(&[3.0, 4.0]);
        assert_eq!(of, vec![0, 1]);
        assert_eq!((t[2].episodes, t[2].range_m), (0, None));
        let sr = sr_in(&[vec![1.0, 0.0]], &of, 2);
        assert_eq!(sr, Estimate::undefined("no episode in this tercile"));
    }
}
