//! What a comparison concludes, beyond its interval: a verdict a blind agent could earn is no
//! verdict (the blind-level rule), and the paper's claims are tested as one family (Holm).
//!
//! The blind-level rule, on one split: an agent clears the blind agents' level when, against
//! each blind agent (Forward-Only and Random), its paired difference in SR or in SPL has a 95%
//! interval above zero; otherwise it is at the blind agents' level (the paired form: both the
//! SR and the SPL difference against some blind agent hold zero or lie below it). A
//! comparison in which a side is at that level concludes `blind_level` whatever its interval
//! says. The side checked is `a` whenever it is a learned agent, and `b` when it is a learned
//! agent evaluated as itself (not a blind agent, nor SASRA given shuffled instructions, which
//! a control expects to be blind).

use super::{common_seeds, Comparison, Report, Results, VAL_SEEN, VAL_UNSEEN};
use crate::plan::{agents, Agent, Metric};
use crate::stats::{holm, paired, Interval, Verdict, FAMILY_ALPHA, RESAMPLES};
use serde::Serialize;
use std::collections::BTreeMap;

/// The blind agents every learned agent must clear.
const BLIND: [Agent; 2] = [Agent::Forward, Agent::Random];

/// What a comparison concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Conclusion {
    /// The interval is above zero, no side is at the blind agents' level, and for a claim of
    /// the paper the difference survives Holm's correction.
    Supports,
    /// The same, below zero.
    Contradicts,
    /// The interval holds zero.
    CannotTell,
    /// A side is at the blind agents' level on this split, so no difference between the two
    /// means anything yet.
    BlindLevel,
    /// The interval is on one side of zero, but the claim does not survive Holm's correction
    /// over the paper's claims at family-wise 0.05.
    CannotTellAfterHolm,
}

impl From<Verdict> for Conclusion {
    fn from(v: Verdict) -> Conclusion {
        match v {
            Verdict::Supports => Conclusion::Supports,
            Verdict::Contradicts => Conclusion::Contradicts,
            Verdict::CannotTell => Conclusion::CannotTell,
        }
    }
}

impl Conclusion {
    /// Its value in JSON and CSV.
    pub fn key(self) -> &'static str {
        match self {
            Conclusion::Supports => "supports",
            Conclusion::Contradicts => "contradicts",
            Conclusion::CannotTell => "cannot_tell",
            Conclusion::BlindLevel => "blind_level",
            Conclusion::CannotTellAfterHolm => "cannot_tell_after_holm",
        }
    }
}

/// One learned agent against the blind agents on one split.
#[derive(Clone, Debug, Serialize)]
pub struct BlindCheck {
    pub agent: String,
    pub split: &'static str,
    pub seeds: usize,
    pub episodes: usize,
    /// The agent minus each blind agent, paired, in SR and in SPL.
    pub against: Vec<BlindDifference>,
    pub at_blind_level: bool,
}

/// A learned agent minus a blind one in one metric, on the same episodes and seeds.
#[derive(Clone, Debug, Serialize)]
pub struct BlindDifference {
    pub blind: String,
    pub metric: &'static str,
    pub difference: Interval,
}

impl BlindCheck {
    /// At the blind agents' level: against some blind agent, neither SR nor SPL is clearly
    /// above.
    fn decide(against: &[BlindDifference]) -> bool {
        BLIND.iter().any(|b| {
            against
                .iter()
                .filter(|d| d.blind == b.key())
                .all(|d| Verdict::of(&d.difference) != Verdict::Supports)
        })
    }
}

/// Which learned agent is at the blind agents' level on which split.
#[derive(Clone, Debug, Default)]
pub(super) struct BlindLevels(BTreeMap<(String, &'static str), bool>);

impl BlindLevels {
    pub(super) fn of_checks(checks: &[BlindCheck]) -> BlindLevels {
        BlindLevels(
            checks
                .iter()
                .map(|c| ((c.agent.clone(), c.split), c.at_blind_level))
                .collect(),
        )
    }

    /// Sets whether each side of `c` is at the blind agents' level on its split: none for a
    /// side that is not a learned agent evaluated as itself (a blind agent, SASRA with
    /// shuffled instructions), which no check names.
    pub(super) fn mark(&self, c: &mut Comparison) {
        let of = |side: &str| self.0.get(&(side.to_owned(), c.split)).copied();
        c.a_at_blind_level = of(&c.a);
        c.b_at_blind_level = of(&c.b);
    }
}

impl Results {
    /// Every learned agent against each blind agent on both splits, in SR and SPL.
    pub(super) fn blind_checks(&self) -> Result<Vec<BlindCheck>, String> {
        let mut out = Vec::new();
        for agent in agents()
            .into_iter()
            .filter(|a| matches!(a, Agent::Learned { .. }))
        {
            for split in [VAL_SEEN, VAL_UNSEEN] {
                out.push(self.blind_check(agent, split)?);
            }
        }
        Ok(out)
    }

    fn blind_check(&self, agent: Agent, split: &'static str) -> Result<BlindCheck, String> {
        let mut against = Vec::new();
        let mut grid = (0, 0);
        for blind in BLIND {
            for metric in [Metric::Sr, Metric::Spl] {
                let (x, y) = common_seeds(
                    self.values(agent, split, metric)?,
                    self.values(blind, split, metric)?,
                );
                grid = (x.len(), x[0].len());
                against.push(BlindDifference {
                    blind: blind.key(),
                    metric: metric.name(),
                    difference: paired(&x, &y, RESAMPLES, 79),
                });
            }
        }
        Ok(BlindCheck {
            agent: agent.key(),
            split,
            seeds: grid.0,
            episodes: grid.1,
            at_blind_level: BlindCheck::decide(&against),
            against,
        })
    }
}

/// Holm-Bonferroni over `claims`, one family: each gets its adjusted p-value.
pub(super) fn correct_for_many(claims: &mut [Comparison]) {
    let p: Vec<f64> = claims.iter().map(|c| c.p_value).collect();
    for (c, adjusted) in claims.iter_mut().zip(holm(&p)) {
        c.p_holm = Some(adjusted);
    }
}

impl Comparison {
    /// Sets `conclusion` from the verdict, the blind-level checks and the Holm-adjusted
    /// p-value: a side at the blind agents' level first, then a verdict on one side of zero
    /// that Holm's correction does not keep.
    pub(super) fn conclude(&mut self) {
        self.conclusion =
            if self.a_at_blind_level == Some(true) || self.b_at_blind_level == Some(true) {
                Conclusion::BlindLevel
            } else if self.verdict != Verdict::CannotTell
                && self.p_holm.is_some_and(|p| p > FAMILY_ALPHA)
            {
                Conclusion::CannotTellAfterHolm
            } else {
                Conclusion::from(self.verdict)
            };
    }

    /// The conclusion as comparisons.md writes it.
    pub fn conclusion_text(&self) -> String {
        match self.conclusion {
            Conclusion::Supports => "supports".into(),
            Conclusion::Contradicts => "contradicts".into(),
            Conclusion::CannotTell => "cannot tell".into(),
            Conclusion::CannotTellAfterHolm => "cannot tell after Holm".into(),
            Conclusion::BlindLevel => {
                let a = side_name(&self.a);
                let who = match (self.b_at_blind_level, self.a_at_blind_level) {
                    (Some(true), Some(true)) => format!("baseline and {a}"),
                    (Some(true), _) => "baseline".into(),
                    _ => a,
                };
                format!("cannot tell: {who} at the blind agents' level")
            }
        }
    }
}

/// How a side's conclusion names it: the model's label (`SASRA` for `sasra/dagger`).
fn side_name(key: &str) -> String {
    let arm = key.split('/').next().unwrap_or(key);
    crate::plan::arm(arm).map_or_else(|| key.to_owned(), |a| a.label.to_owned())
}

fn signed(i: &Interval) -> String {
    format!("{:+.3} [{:+.3}, {:+.3}]", i.mean, i.lo, i.hi)
}

/// A p-value as the tables write it.
fn p_cell(p: f64) -> String {
    if p < 0.001 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

impl Report {
    /// The paired tests of the paper's claims, the controls, the blind-level checks and the
    /// timer control.
    pub fn comparisons_md(&self) -> String {
        let mut s = self.heading("The paper's claims, tested by paired differences");
        s = s.replace("; the paper's figure on the line below", "");
        s += &self.rules_md();
        for (title, rows) in [
            ("Claims of the paper", &self.claims),
            ("Controls (not in the paper)", &self.controls),
        ] {
            s += &format!(
                "## {title}\n\n| claim | a | b | split | seeds | difference | p | Holm p | interval | verdict | paper |\n\
                 |---|---|---|---|---|---|---|---|---|---|---|\n"
            );
            for c in rows.iter() {
                s += &format!(
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | **{}** | {} |\n",
                    c.claim,
                    c.a,
                    c.b,
                    c.split,
                    c.seeds,
                    signed(&c.difference),
                    p_cell(c.p_value),
                    c.p_holm.map_or("(not in the family)".into(), p_cell),
                    c.verdict.name(),
                    c.conclusion_text(),
                    c.paper.map_or(String::new(), |p| format!("{p:+.2}"))
                );
            }
            s += "\n";
        }
        s += &self.blind_md();
        s += &self.timer_control.md();
        s
    }

    fn rules_md(&self) -> String {
        format!(
            "How to read a row:\n\n\
             - **difference**: a minus b on the same episodes and seeds (for TL and NE, b minus a), so positive \
             always means a is better, with its 95% paired bootstrap interval (seeds and episodes resampled, \
             {RESAMPLES} resamples). **interval** is what it alone says: `supports` above zero, `contradicts` \
             below, `cannot tell` when it holds zero.\n\
             - **p**: the two-sided paired bootstrap p-value of a zero difference, from the same resamples: \
             2 min(1 + #(d* <= 0), 1 + #(d* >= 0)) / (1 + {RESAMPLES}), at most 1.\n\
             - **Holm p**: p adjusted by Holm-Bonferroni (step-down) over the family of the paper's {} claims \
             (the controls are not in it). A `supports` or `contradicts` whose Holm p exceeds {FAMILY_ALPHA} \
             reads `cannot tell after Holm`: at family-wise {FAMILY_ALPHA}, the claims cannot all be told at once.\n\
             - **blind level**: on a split, a learned agent clears the blind agents' level when, against each \
             blind agent (Forward-Only and Random), its paired difference in SR or in SPL has a 95% interval \
             above zero; otherwise it is at the blind agents' level (both its SR and its SPL difference \
             against some blind agent hold zero or lie below it). A comparison whose baseline (b) or whose \
             a side (SASRA, in most claims) is at that level reads `cannot tell: baseline at the blind \
             agents' level` (or names a), whatever its interval says: a difference a blind agent could \
             earn proves nothing. It is checked for a learned a, and for b when b is a learned agent as \
             itself (not a blind agent, nor SASRA with shuffled instructions). The checks are listed \
             below the controls.\n\
             - **verdict**: what the row concludes, these rules applied in order: blind level, then Holm. \
             In report.json and comparisons.csv it is `verdict` (`supports`, `contradicts`, \
             `cannot_tell`, `blind_level`, `cannot_tell_after_holm`); `interval_verdict` there is the interval's.\n\n",
            self.claims.len()
        )
    }

    fn blind_md(&self) -> String {
        let mut s = String::from(
            "## Learned agents against the blind agents\n\n\
             Paired differences, agent minus blind agent, on the same episodes and seeds.\n\n\
             | agent | split | seeds | SR - Forward-Only | SPL - Forward-Only | SR - Random | SPL - Random | at the blind agents' level |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for c in &self.blind_level {
            s += &format!("| {} | {} | {} | ", c.agent, c.split, c.seeds);
            for d in &c.against {
                s += &format!("{} | ", signed(&d.difference));
            }
            s += if c.at_blind_level {
                "**yes** |\n"
            } else {
                "no |\n"
            };
        }
        s + "\n"
    }

    /// The comparisons as CSV: `interval_verdict` is the interval's, `verdict` what the row
    /// concludes (see comparisons.md).
    pub fn comparisons_csv(&self) -> String {
        let mut s = String::from(
            "kind,claim,a,b,split,metric,seeds,episodes,difference,lo,hi,p_value,p_holm,interval_verdict,verdict,a_at_blind_level,b_at_blind_level,paper\n",
        );
        let opt = |b: Option<bool>| b.map_or(String::new(), |b| b.to_string());
        for (kind, rows) in [("claim", &self.claims), ("control", &self.controls)] {
            for c in rows.iter() {
                s += &format!(
                    "{kind},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    c.claim.replace('"', "'"),
                    c.a,
                    c.b,
                    c.split,
                    c.metric,
                    c.seeds,
                    c.episodes,
                    c.difference.mean,
                    c.difference.lo,
                    c.difference.hi,
                    c.p_value,
                    c.p_holm.map_or(String::new(), |p| p.to_string()),
                    c.verdict.name(),
                    c.conclusion.key(),
                    opt(c.a_at_blind_level),
                    opt(c.b_at_blind_level),
                    c.paper.map_or(String::new(), |p| p.to_string())
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Interval;

    fn claim(p_value: f64, lo: f64) -> Comparison {
        let mut c = Comparison::new(
            "c".into(),
            "sasra/dagger".into(),
            "cma/dagger".into(),
            VAL_SEEN,
            "SPL",
        );
        c.difference = Interval {
            mean: lo + 0.1,
            lo,
            hi: lo + 0.2,
        };
        c.verdict = Verdict::of(&c.difference);
        c.p_value = p_value;
        c
    }

    #[test]
    fn only_the_claims_holm_keeps_still_support() {
        // Raw p 0.02, 0.03, 0.04, each interval above zero: Holm over three gives 0.06 for
        // all, none survives. With a fourth at 0.001, that one survives (0.004) and the rest
        // do not (0.06).
        let mut three: Vec<Comparison> = [0.02, 0.03, 0.04].map(|p| claim(p, 0.01)).into();
        correct_for_many(&mut three);
        three.iter_mut().for_each(Comparison::conclude);
        for c in &three {
            assert!((c.p_holm.unwrap() - 0.06).abs() < 1e-12, "{c:?}");
            assert_eq!(c.verdict, Verdict::Supports);
            assert_eq!(c.conclusion, Conclusion::CannotTellAfterHolm);
            assert_eq!(c.conclusion_text(), "cannot tell after Holm");
        }
        let mut four: Vec<Comparison> = [0.03, 0.001, 0.04, 0.02].map(|p| claim(p, 0.01)).into();
        correct_for_many(&mut four);
        four.iter_mut().for_each(Comparison::conclude);
        let kept: Vec<Conclusion> = four.iter().map(|c| c.conclusion).collect();
        use Conclusion::{CannotTellAfterHolm as Lost, Supports};
        assert_eq!(kept, [Lost, Supports, Lost, Lost]);
        // Holm, not Bonferroni: 0.01, 0.02, 0.04 all survive (0.03, 0.04, 0.04).
        let mut step: Vec<Comparison> = [0.04, 0.01, 0.02].map(|p| claim(p, 0.01)).into();
        correct_for_many(&mut step);
        step.iter_mut().for_each(Comparison::conclude);
        assert!(step.iter().all(|c| c.conclusion == Conclusion::Supports));
        // A control is not in the family: its verdict stands.
        let mut control = claim(0.04, 0.01);
        control.conclude();
        assert_eq!(control.conclusion, Conclusion::Supports);
    }

    #[test]
    fn a_side_at_the_blind_level_overrides_every_verdict_and_is_named() {
        let mut c = claim(0.001, 0.05);
        c.p_holm = Some(0.001);
        c.b_at_blind_level = Some(true);
        c.a_at_blind_level = Some(false);
        c.conclude();
        assert_eq!(c.conclusion, Conclusion::BlindLevel);
        assert_eq!(
            c.conclusion_text(),
            "cannot tell: baseline at the blind agents' level"
        );
        c.b_at_blind_level = None;
        c.a_at_blind_level = Some(true);
        c.conclude();
        assert_eq!(
            c.conclusion_text(),
            "cannot tell: SASRA at the blind agents' level"
        );
        c.b_at_blind_level = Some(true);
        assert_eq!(
            c.conclusion_text(),
            "cannot tell: baseline and SASRA at the blind agents' level"
        );
        assert_eq!(
            serde_json::to_value(c.conclusion).unwrap(),
            serde_json::json!("blind_level")
        );
    }

    #[test]
    fn an_agent_clears_the_blind_level_only_above_every_blind_agent() {
        let d = |blind: Agent, metric: &'static str, lo: f64| BlindDifference {
            blind: blind.key(),
            metric,
            difference: Interval {
                mean: lo + 0.1,
                lo,
                hi: lo + 0.2,
            },
        };
        use Agent::{Forward, Random};
        // Above Forward-Only in SPL only, above Random in SR only: clears.
        let clears = [
            d(Forward, "SR", -0.01),
            d(Forward, "SPL", 0.02),
            d(Random, "SR", 0.03),
            d(Random, "SPL", 0.0),
        ];
        assert!(!BlindCheck::decide(&clears));
        // Above Random in both, but Forward-Only's SR and SPL intervals reach it.
        let blind = [
            d(Forward, "SR", 0.0),
            d(Forward, "SPL", -0.05),
            d(Random, "SR", 0.03),
            d(Random, "SPL", 0.02),
        ];
        assert!(BlindCheck::decide(&blind));
    }
}
