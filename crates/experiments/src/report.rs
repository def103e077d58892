//! The tables, the paired tests of the paper's claims and the controls, from the evaluated
//! episodes of every agent.
//!
//! - [`verdicts`]: what a comparison concludes: the blind-level rule and Holm's correction.
//! - [`timer`]: the timer control, whether an agent stops where it got to or after a count.

use crate::plan::{agents, paper_table1, paper_table2, Agent, Metric, Phase, ARMS, METRICS};
use crate::stats::{bootstrap, paired_test, Interval, PairedTest, Verdict, RESAMPLES};
use sasra_eval::EpisodeLine;
use serde::Serialize;
use std::collections::BTreeMap;

pub mod timer;
pub mod verdicts;

pub use timer::{reference_path_m, TimerControl};
pub use verdicts::{BlindCheck, Conclusion};

/// The validation splits, and the instruction-shuffled val_unseen of the control.
pub const VAL_SEEN: &str = "val_seen";
pub const VAL_UNSEEN: &str = "val_unseen";
pub const VAL_UNSEEN_SHUFFLED: &str = "val_unseen_shuffled";
/// val_unseen's episodes, walked by SASRA with its decoder's step encoding held at t = 0 (the
/// timer control: does SASRA stop by its clock?).
pub const VAL_UNSEEN_STEP0: &str = "val_unseen_step0";

/// Every evaluation `reproduce` made: for each (agent, split), one list of episodes per seed
/// it was evaluated at, in the order of `seeds`: all of them, or the first few for an agent
/// trained at fewer seeds than the others. A figure is over the seeds its agent has; a
/// comparison over the seeds both sides have.
#[derive(Clone, Debug, Default)]
pub struct Results {
    pub scale: String,
    pub seeds: Vec<u64>,
    pub evals: BTreeMap<(Agent, &'static str), Vec<Vec<EpisodeLine>>>,
    /// For the timer control: each split's reference path lengths (m, [`reference_path_m`]) by
    /// episode id. A split without them has no timer control; one with them must hold every
    /// episode evaluated there.
    pub reference_path_m: BTreeMap<&'static str, BTreeMap<u64, f64>>,
}

/// One agent's figures on one split: each metric's mean and interval over seeds and episodes.
#[derive(Clone, Debug, Serialize)]
pub struct Figures {
    pub episodes: usize,
    pub seeds: usize,
    pub metrics: BTreeMap<&'static str, Interval>,
}

/// A row of Table 1.
#[derive(Clone, Debug, Serialize)]
pub struct Row1 {
    pub agent: String,
    pub label: String,
    pub regime: Option<Phase>,
    pub val_seen: Figures,
    pub val_unseen: Figures,
    /// The paper's SR, SPL, nDTW, TL, NE on each split.
    pub paper_val_seen: Option<[f64; 5]>,
    pub paper_val_unseen: Option<[f64; 5]>,
}

/// A row of Table 2 (val_seen).
#[derive(Clone, Debug, Serialize)]
pub struct Row2 {
    pub row: usize,
    pub sm: bool,
    pub had: bool,
    pub da: bool,
    pub agent: String,
    pub val_seen: Figures,
    pub paper: [f64; 5],
}

/// A paired comparison: `a` against `b` on the same episodes and seeds.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// What is claimed (the paper's text), or what the control asks.
    pub claim: String,
    pub a: String,
    pub b: String,
    pub split: &'static str,
    pub metric: &'static str,
    /// How many seeds, and episodes per seed, the difference is over.
    pub seeds: usize,
    pub episodes: usize,
    /// `a - b` with its 95% interval (for TL and NE, `b - a`, so positive is always "a is
    /// better").
    pub difference: Interval,
    /// What the interval alone says, before the blind-level rule and Holm's correction: read
    /// `conclusion` (`interval_verdict` in the JSON).
    #[serde(rename = "interval_verdict")]
    pub verdict: Verdict,
    /// The two-sided paired bootstrap p-value of a zero difference ([`paired_test`]).
    pub p_value: f64,
    /// `p_value` adjusted by Holm-Bonferroni over the paper's claims; none for a control.
    pub p_holm: Option<f64>,
    /// Whether `a`, and `b`, is at the blind agents' level on this split; none where that is
    /// not asked (a blind agent, an agent given shuffled instructions).
    pub a_at_blind_level: Option<bool>,
    pub b_at_blind_level: Option<bool>,
    /// What the comparison concludes, the blind-level rule and Holm's correction applied
    /// (`verdict` in the JSON: what a tool filtering on it must read).
    #[serde(rename = "verdict")]
    pub conclusion: Conclusion,
    /// The same difference in the paper's tables, where it has both figures.
    pub paper: Option<f64>,
}

impl Comparison {
    fn new(claim: String, a: String, b: String, split: &'static str, metric: &'static str) -> Self {
        Comparison {
            claim,
            a,
            b,
            split,
            metric,
            seeds: 0,
            episodes: 0,
            difference: Interval {
                mean: 0.0,
                lo: 0.0,
                hi: 0.0,
            },
            verdict: Verdict::CannotTell,
            p_value: 1.0,
            p_holm: None,
            a_at_blind_level: None,
            b_at_blind_level: None,
            conclusion: Conclusion::CannotTell,
            paper: None,
        }
    }

    /// The same with the test of `x - y`, `x[seed][episode]`.
    fn tested(self, x: &[Vec<f64>], y: &[Vec<f64>], rng_seed: u64) -> Self {
        let PairedTest {
            difference,
            p_value,
        } = paired_test(x, y, RESAMPLES, rng_seed);
        let verdict = Verdict::of(&difference);
        Comparison {
            seeds: x.len(),
            episodes: x.first().map_or(0, Vec::len),
            difference,
            verdict,
            p_value,
            conclusion: Conclusion::from(verdict),
            ..self
        }
    }
}

/// Everything `reproduce` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub scale: String,
    pub seeds: Vec<u64>,
    pub table1: Vec<Row1>,
    pub table2: Vec<Row2>,
    pub claims: Vec<Comparison>,
    pub controls: Vec<Comparison>,
    /// Every learned agent against the blind agents, on each split.
    pub blind_level: Vec<BlindCheck>,
    pub timer_control: TimerControl,
}

impl Results {
    /// `values[seed][episode]` of `metric` for `agent` on `split`, episodes in id order.
    fn values(
        &self,
        agent: Agent,
        split: &'static str,
        metric: Metric,
    ) -> Result<Vec<Vec<f64>>, String> {
        let per_seed = self
            .evals
            .get(&(agent, split))
            .ok_or_else(|| format!("no evaluation of {} on {split}", agent.key()))?;
        Ok(per_seed
            .iter()
            .map(|eps| eps.iter().map(|e| metric.of(e)).collect())
            .collect())
    }

    /// Checks that every evaluation holds one list per seed, each sorted by id, and that
    /// every agent of a split ran the same episodes.
    fn check(&mut self) -> Result<(), String> {
        let mut ids: BTreeMap<&'static str, (String, Vec<u64>)> = BTreeMap::new();
        for ((agent, split), per_seed) in self.evals.iter_mut() {
            if per_seed.is_empty() || per_seed.len() > self.seeds.len() {
                return Err(format!(
                    "{} on {split}: {} seeds evaluated, expected 1 to {}",
                    agent.key(),
                    per_seed.len(),
                    self.seeds.len()
                ));
            }
            for (seed, eps) in self.seeds.iter().zip(per_seed.iter_mut()) {
                eps.sort_by_key(|e| e.episode_id);
                let these: Vec<u64> = eps.iter().map(|e| e.episode_id).collect();
                if these.is_empty() {
                    return Err(format!(
                        "{} on {split}, seed {seed}: no episodes",
                        agent.key()
                    ));
                }
                match ids.get(split) {
                    None => {
                        ids.insert(split, (agent.key(), these));
                    }
                    Some((first, want)) if *want != these => {
                        return Err(format!(
                            "{} on {split}, seed {seed}: {} episodes that differ from those {first} ran ({}); \
                             every agent must run the same episodes",
                            agent.key(),
                            these.len(),
                            want.len()
                        ))
                    }
                    Some(_) => {}
                }
            }
        }
        for (split, (_, want)) in &ids {
            let Some(lengths) = self.reference_path_m.get(split) else {
                continue;
            };
            if let Some(id) = want.iter().find(|id| !lengths.contains_key(id)) {
                return Err(format!(
                    "{split}: episode {id} has no reference path length, but the split has some"
                ));
            }
        }
        Ok(())
    }

    fn figures(&self, agent: Agent, split: &'static str) -> Result<Figures, String> {
        let mut metrics = BTreeMap::new();
        let (mut seeds, mut episodes) = (0, 0);
        for (i, m) in METRICS.iter().enumerate() {
            let v = self.values(agent, split, *m)?;
            (seeds, episodes) = (v.len(), v[0].len());
            metrics.insert(m.name(), bootstrap(&v, RESAMPLES, 1000 + i as u64));
        }
        Ok(Figures {
            episodes,
            seeds,
            metrics,
        })
    }

    fn compare(
        &self,
        claim: &str,
        a: Agent,
        b: Agent,
        split: &'static str,
        metric: Metric,
        paper: Option<f64>,
    ) -> Result<Comparison, String> {
        let (x, y) = common_seeds(
            self.values(a, split, metric)?,
            self.values(b, split, metric)?,
        );
        let (x, y) = if metric.higher_is_better() {
            (x, y)
        } else {
            (y, x)
        };
        Ok(Comparison {
            paper,
            ..Comparison::new(claim.to_owned(), a.key(), b.key(), split, metric.name())
                .tested(&x, &y, 77)
        })
    }

    /// The tables and comparisons.
    ///
    /// # Errors
    /// A missing evaluation, or evaluations whose seeds or episodes do not line up, named.
    pub fn report(mut self) -> Result<Report, String> {
        self.check()?;
        let mut table1 = Vec::new();
        for agent in agents() {
            let beyond = matches!(agent, Agent::Learned { arm, .. }
                if crate::plan::arm(arm).is_some_and(|a| a.beyond_paper()));
            let paper = paper_table1(agent);
            if paper.is_none() && !beyond {
                continue;
            }
            table1.push(Row1 {
                agent: agent.key(),
                label: agent.label(),
                regime: match agent {
                    Agent::Learned { phase, .. } => Some(phase),
                    _ => None,
                },
                val_seen: self.figures(agent, VAL_SEEN)?,
                val_unseen: self.figures(agent, VAL_UNSEEN)?,
                paper_val_seen: paper.map(|p| p.0),
                paper_val_unseen: paper.map(|p| p.1),
            });
        }
        let mut table2 = Vec::new();
        for (row, [sm, had, da], agent, paper) in paper_table2() {
            table2.push(Row2 {
                row,
                sm,
                had,
                da,
                agent: agent.key(),
                val_seen: self.figures(agent, VAL_SEEN)?,
                paper,
            });
        }
        let blind_level = self.blind_checks()?;
        let levels = verdicts::BlindLevels::of_checks(&blind_level);
        let mut claims = self.claims()?;
        let mut controls = self.controls()?;
        verdicts::correct_for_many(&mut claims);
        for c in claims.iter_mut().chain(controls.iter_mut()) {
            levels.mark(c);
            c.conclude();
        }
        let timer_control = self.timer_control()?;
        Ok(Report {
            scale: self.scale,
            seeds: self.seeds,
            table1,
            table2,
            claims,
            controls,
            blind_level,
            timer_control,
        })
    }

    fn claims(&self) -> Result<Vec<Comparison>, String> {
        let l = |arm, phase| Agent::Learned { arm, phase };
        let paper_diff = |a: Agent, b: Agent, split: &str, metric: Metric| -> Option<f64> {
            let col = [Metric::Sr, Metric::Spl]
                .iter()
                .position(|m| *m == metric)?;
            let pick = |x: Agent| {
                if let Some(t1) = paper_table1(x) {
                    return Some(if split == VAL_SEEN {
                        t1.0[col]
                    } else {
                        t1.1[col]
                    });
                }
                let t2 = paper_table2();
                (split == VAL_SEEN)
                    .then(|| t2.iter().find(|r| r.2 == x).map(|r| r.3[col]))
                    .flatten()
            };
            Some(((pick(a)? - pick(b)?) * 1000.0).round() / 1000.0)
        };
        let mut out = Vec::new();
        let mut push = |claim: &str, a, b, split, metric| -> Result<(), String> {
            let paper = paper_diff(a, b, split, metric);
            out.push(self.compare(claim, a, b, split, metric, paper)?);
            Ok(())
        };
        for phase in [Phase::Dagger, Phase::Tf] {
            for split in [VAL_SEEN, VAL_UNSEEN] {
                for (base, name) in [("seq2seq", "Seq2Seq"), ("cma", "CMA")] {
                    let claim = format!("SASRA over {name} in SPL ({})", phase_name(phase));
                    push(
                        &claim,
                        l("sasra", phase),
                        l(base, phase),
                        split,
                        Metric::Spl,
                    )?;
                }
            }
        }
        for split in [VAL_SEEN, VAL_UNSEEN] {
            for base in ["seq2seq-sm", "cma-sm"] {
                let label = crate::plan::arm(base).map_or(base, |a| a.label);
                let claim = format!("SASRA over {label} in SPL (DAgger)");
                push(
                    &claim,
                    l("sasra", Phase::Dagger),
                    l(base, Phase::Dagger),
                    split,
                    Metric::Spl,
                )?;
            }
        }
        for a in ARMS.iter().filter(|a| a.dagger) {
            for split in [VAL_SEEN, VAL_UNSEEN] {
                let claim = format!("DAgger over teacher forcing for {} in SPL", a.label);
                push(
                    &claim,
                    l(a.key, Phase::Dagger),
                    l(a.key, Phase::Tf),
                    split,
                    Metric::Spl,
                )?;
            }
        }
        for metric in [Metric::Sr, Metric::Spl] {
            let m = metric.name();
            push(
                &format!("the semantic map helps SASRA in {m} (Table 2, row 3 over row 2)"),
                l("sasra", Phase::Tf),
                l("sasra-no-sm", Phase::Tf),
                VAL_SEEN,
                metric,
            )?;
            push(
                &format!(
                    "the hybrid action decoder helps SASRA in {m} (Table 2, row 3 over row 1)"
                ),
                l("sasra", Phase::Tf),
                l("sasra-no-had", Phase::Tf),
                VAL_SEEN,
                metric,
            )?;
        }
        Ok(out)
    }

    /// `agent` on val_unseen against itself on `altered` (the same episodes under a changed
    /// condition: shuffled instructions, a held clock), paired over the seeds both have.
    fn altered(
        &self,
        agent: Agent,
        altered: &'static str,
        claim: String,
        b: String,
        metric: Metric,
        rng_seed: u64,
    ) -> Result<Comparison, String> {
        let (x, y) = common_seeds(
            self.values(agent, VAL_UNSEEN, metric)?,
            self.values(agent, altered, metric)?,
        );
        Ok(
            Comparison::new(claim, agent.key(), b, VAL_UNSEEN, metric.name())
                .tested(&x, &y, rng_seed),
        )
    }

    fn controls(&self) -> Result<Vec<Comparison>, String> {
        let sasra = Agent::Learned {
            arm: "sasra",
            phase: Phase::Dagger,
        };
        let mut out = Vec::new();
        if self.evals.contains_key(&(sasra, VAL_UNSEEN_SHUFFLED)) {
            for metric in [Metric::Sr, Metric::Spl] {
                let claim = format!(
                    "SASRA (DAgger) follows its instructions: {} with its own instruction over another path's",
                    metric.name()
                );
                let b = format!("{} with shuffled instructions", sasra.key());
                out.push(self.altered(sasra, VAL_UNSEEN_SHUFFLED, claim, b, metric, 78)?);
            }
        }
        for phase in [Phase::Tf, Phase::Dagger] {
            let agent = Agent::Learned {
                arm: "sasra",
                phase,
            };
            if !self.evals.contains_key(&(agent, VAL_UNSEEN_STEP0)) {
                continue;
            }
            for metric in [Metric::Sr, Metric::Spl] {
                let claim = format!(
                    "{} leans on its decoder's clock: {} with its step encoding over the same weights with it held at t = 0",
                    agent.label(),
                    metric.name()
                );
                let b = format!("{} with its step encoding held at t = 0", agent.key());
                let seed = 79 + phase as u64;
                out.push(self.altered(agent, VAL_UNSEEN_STEP0, claim, b, metric, seed)?);
            }
        }
        let dir = Agent::Learned {
            arm: "sasra-dir",
            phase: Phase::Tf,
        };
        if self.evals.contains_key(&(dir, VAL_SEEN)) {
            let gaussian = Agent::Learned {
                arm: "sasra",
                phase: Phase::Tf,
            };
            for split in [VAL_SEEN, VAL_UNSEEN] {
                for metric in [Metric::Sr, Metric::Spl] {
                    out.push(self.compare(
                        &format!(
                            "a direction-aware map encoding helps SASRA in {} (teacher forcing)",
                            metric.name()
                        ),
                        dir,
                        gaussian,
                        split,
                        metric,
                        None,
                    )?);
                }
            }
        }
        for split in [VAL_SEEN, VAL_UNSEEN] {
            out.push(self.compare(
                "SASRA (DAgger) beats the blind Forward-Only agent in SR",
                sasra,
                Agent::Forward,
                split,
                Metric::Sr,
                None,
            )?);
        }
        Ok(out)
    }
}

/// `x` and `y`, `[seed][episode]`, cut to the seeds both have: the first ones ([`Results`]).
fn common_seeds(mut x: Vec<Vec<f64>>, mut y: Vec<Vec<f64>>) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let k = x.len().min(y.len());
    x.truncate(k);
    y.truncate(k);
    (x, y)
}

fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Tf => "teacher forcing",
        Phase::Dagger => "DAgger",
    }
}

fn cell(i: &Interval, metric: &str) -> String {
    let d = if matches!(metric, "TL" | "NE") { 2 } else { 3 };
    format!("{:.d$} [{:.d$}, {:.d$}]", i.mean, i.lo, i.hi)
}

/// "1 seed", "3 seeds".
fn seeds_phrase(n: usize) -> String {
    format!("{n} seed{}", if n == 1 { "" } else { "s" })
}

/// "2 seeds" when every row has as many, "1 to 2 seeds (each row says)" when not.
fn seeds_range(rows: impl Iterator<Item = usize>) -> String {
    let (lo, hi) = rows.fold((usize::MAX, 0), |(lo, hi), n| (lo.min(n), hi.max(n)));
    if lo >= hi {
        seeds_phrase(hi)
    } else {
        format!("{lo} to {hi} seeds (each row says)")
    }
}

const TABLE_METRICS: [&str; 5] = ["SR", "SPL", "nDTW", "TL", "NE"];

impl Report {
    fn heading(&self, what: &str) -> String {
        let seeds: Vec<String> = self.seeds.iter().map(u64::to_string).collect();
        format!(
            "# {what}, {}\n\nOurs: mean over seeds {} and episodes, with its 95% bootstrap interval over both; \
             the paper's figure on the line below. Every agent of a split ran the same episodes.\n\n",
            self.scale,
            seeds.join(", ")
        )
    }

    /// Table 1 laid out like the paper's, ours above the paper's for each row.
    pub fn table1_md(&self) -> String {
        let mut s = self.heading("Table 1");
        if let Some(r) = self.table1.first() {
            s += &format!(
                "val_seen: {} episodes; val_unseen: {} episodes; {}.\n\n",
                r.val_seen.episodes,
                r.val_unseen.episodes,
                seeds_range(self.table1.iter().map(|r| r.val_seen.seeds))
            );
        }
        s += "| Model | Teacher forcing | DAgger | | ";
        for split in ["seen", "unseen"] {
            for m in TABLE_METRICS {
                s += &format!("{split} {m} | ");
            }
        }
        s += "seeds |\n|---|---|---|---|";
        s += &"---|".repeat(11);
        s += "\n";
        for r in &self.table1 {
            let name = r.label.split(" (").next().unwrap_or(&r.label);
            let (tf, da) = match r.regime {
                Some(Phase::Tf) => ("✓", ""),
                Some(Phase::Dagger) => ("", "✓"),
                None => ("", ""),
            };
            s += &format!("| {name} | {tf} | {da} | ours | ");
            for f in [&r.val_seen, &r.val_unseen] {
                for m in TABLE_METRICS {
                    s += &format!("{} | ", cell(&f.metrics[m], m));
                }
            }
            s += &format!("{} | \n| | | | paper | ", r.val_seen.seeds);
            for p in [r.paper_val_seen, r.paper_val_unseen] {
                match p {
                    Some(p) => p.iter().for_each(|v| s += &format!("{v:.2} | ")),
                    None => s += &"not in the paper | ".repeat(5),
                }
            }
            s += " | \n";
        }
        s
    }

    /// Table 2 (val_seen) laid out like the paper's.
    pub fn table2_md(&self) -> String {
        let mut s = self.heading("Table 2 (val_seen)");
        if let Some(r) = self.table2.first() {
            s += &format!(
                "val_seen: {} episodes; {}.\n\n",
                r.val_seen.episodes,
                seeds_range(self.table2.iter().map(|r| r.val_seen.seeds))
            );
        }
        s += "| # | SM | HAD | DA | | SR | SPL | nDTW | TL | NE | seeds |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
        let tick = |b: bool| if b { "✓" } else { "" };
        for r in &self.table2 {
            s += &format!(
                "| {} | {} | {} | {} | ours | ",
                r.row,
                tick(r.sm),
                tick(r.had),
                tick(r.da)
            );
            for m in TABLE_METRICS {
                s += &format!("{} | ", cell(&r.val_seen.metrics[m], m));
            }
            s += &format!("{} | \n| | | | | paper | ", r.val_seen.seeds);
            for v in r.paper {
                s += &format!("{v:.2} | ");
            }
            s += " | \n";
        }
        s
    }

    /// Table 1 and Table 2 as CSV: one line per (table, agent, split, metric).
    pub fn tables_csv(&self) -> String {
        let mut s = String::from("table,agent,split,metric,mean,lo,hi,paper,episodes,seeds\n");
        let paper_of = |p: Option<[f64; 5]>, m: &str| {
            let i = TABLE_METRICS.iter().position(|x| *x == m)?;
            p.map(|p| p[i])
        };
        let mut line =
            |table: &str, agent: &str, split: &str, f: &Figures, paper: Option<[f64; 5]>| {
                for (m, i) in &f.metrics {
                    s += &format!(
                        "{table},{agent},{split},{m},{},{},{},{},{},{}\n",
                        i.mean,
                        i.lo,
                        i.hi,
                        paper_of(paper, m).map_or(String::new(), |p| p.to_string()),
                        f.episodes,
                        f.seeds
                    );
                }
            };
        for r in &self.table1 {
            line("1", &r.agent, VAL_SEEN, &r.val_seen, r.paper_val_seen);
            line("1", &r.agent, VAL_UNSEEN, &r.val_unseen, r.paper_val_unseen);
        }
        for r in &self.table2 {
            line("2", &r.agent, VAL_SEEN, &r.val_seen, Some(r.paper));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(id: u64, success: f64, spl: f64) -> EpisodeLine {
        EpisodeLine {
            episode_id: id,
            metrics: sasra_metrics::EpisodeMetrics {
                distance_to_goal: 5.0 - 3.0 * success,
                success,
                spl,
                ndtw: 0.3,
                sdtw: 0.0,
                path_length: 4.0,
                oracle_success: success,
                steps_taken: 40.0,
            },
            actions: vec![1, 0],
        }
    }

    /// Every agent on both splits; SASRA (DAgger) solves every other episode, all else none.
    fn results() -> Results {
        let mut r = Results {
            scale: "test scale".into(),
            seeds: vec![0],
            ..Results::default()
        };
        let sasra = Agent::Learned {
            arm: "sasra",
            phase: Phase::Dagger,
        };
        for agent in agents() {
            for split in [VAL_SEEN, VAL_UNSEEN] {
                let eps = (0..40)
                    .map(|i| {
                        let s = if agent == sasra && i % 2 == 0 {
                            1.0
                        } else {
                            0.0
                        };
                        line(i, s, s * 0.8)
                    })
                    .collect();
                r.evals.insert((agent, split), vec![eps]);
            }
        }
        r
    }

    #[test]
    fn the_tables_hold_every_row_and_the_claims_follow_the_episodes() {
        let rep = results().report().unwrap();
        assert_eq!(rep.table1.len(), 13);
        assert_eq!(rep.table2.len(), 4);
        let dir = rep.table1.last().unwrap();
        assert_eq!(dir.agent, "sasra-dir/tf");
        assert_eq!(dir.paper_val_seen, None);
        let dir_controls = rep.controls.iter().filter(|c| c.a == "sasra-dir/tf");
        assert_eq!(dir_controls.filter(|c| c.b == "sasra/tf").count(), 4);
        let sasra = rep
            .table1
            .iter()
            .find(|r| r.agent == "sasra/dagger")
            .unwrap();
        assert!((sasra.val_seen.metrics["SR"].mean - 0.5).abs() < 1e-12);
        assert!((sasra.val_seen.metrics["SPL"].mean - 0.4).abs() < 1e-12);
        assert_eq!(sasra.paper_val_unseen.unwrap()[1], 0.22);
        let over = rep
            .claims
            .iter()
            .find(|c| c.a == "sasra/dagger" && c.b == "seq2seq/dagger" && c.split == VAL_UNSEEN)
            .unwrap();
        assert_eq!(over.verdict, Verdict::Supports);
        // Seq2Seq solves nothing, as Forward-Only: the interval's `supports` is not earned.
        assert_eq!(over.conclusion, Conclusion::BlindLevel);
        assert_eq!((over.seeds, over.episodes), (1, 40));
        assert_eq!(over.paper, Some(0.05));
        let tf = rep
            .claims
            .iter()
            .find(|c| c.a == "sasra/tf" && c.b == "seq2seq/tf")
            .unwrap();
        assert_eq!(tf.verdict, Verdict::CannotTell);
        // Table 2 row 3 over row 2 in SPL: the paper's 0.25 - 0.22.
        let sm = rep
            .claims
            .iter()
            .find(|c| c.b == "sasra-no-sm/tf" && c.metric == "SPL")
            .unwrap();
        assert_eq!(sm.paper, Some(0.03));
        // NE is lower-is-better: SASRA's lower NE is a positive difference over Forward's.
        let md = rep.table1_md();
        assert!(md.contains("| SASRA |  | ✓ | ours | 0.500 ["), "{md}");
        assert!(
            md.contains("| SASRA, direction-aware map | ✓ |  | ours |"),
            "{md}"
        );
        assert!(md.contains("| paper | not in the paper |"), "{md}");
        assert!(rep.tables_csv().lines().count() == 1 + 13 * 2 * 6 + 4 * 6);
        let md = rep.comparisons_md();
        assert!(md.contains("**supports**"), "{md}");
        assert!(
            md.contains("**cannot tell: baseline at the blind agents' level**"),
            "{md}"
        );
        assert!(md.contains("## Timer control"), "{md}");
        assert!(md.contains("no reference path lengths were given"), "{md}");
        assert!(rep.table2_md().contains("| 4 | ✓ | ✓ | ✓ | ours |"));
    }

    #[test]
    fn agents_that_ran_different_episodes_are_refused() {
        let mut r = results();
        let fwd = r.evals.get_mut(&(Agent::Forward, VAL_SEEN)).unwrap();
        fwd[0].pop();
        let err = r.report().unwrap_err();
        assert!(err.contains("forward on val_seen"), "{err}");
        let mut r = results();
        r.evals.remove(&(Agent::Random, VAL_UNSEEN));
        assert!(r
            .report()
            .unwrap_err()
            .contains("no evaluation of random on val_unseen"));
    }
}
