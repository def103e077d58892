//! Fabricated evaluations, built in memory, through the whole report: the blind-level rule,
//! Holm's correction over the paper's claims, the seeds every figure says it has, and the
//! timer control.

use sasra_eval::EpisodeLine;
use sasra_experiments::plan::{agents, Agent, Phase};
use sasra_experiments::report::{Comparison, Conclusion, Report, VAL_SEEN, VAL_UNSEEN};
use sasra_experiments::stats::Estimate;
use sasra_experiments::{Results, Verdict};
use sasra_metrics::EpisodeMetrics;

/// What an agent did on one episode.
#[derive(Clone, Copy, Debug)]
struct Ep {
    success: bool,
    steps: f64,
    stopped: bool,
}

const FAIL: Ep = Ep {
    success: false,
    steps: 40.0,
    stopped: true,
};

fn solve(success: bool) -> Ep {
    Ep { success, ..FAIL }
}

fn line(id: u64, e: Ep) -> EpisodeLine {
    let s = if e.success { 1.0 } else { 0.0 };
    EpisodeLine {
        episode_id: id,
        metrics: EpisodeMetrics {
            distance_to_goal: 5.0 - 3.0 * s,
            success: s,
            spl: 0.8 * s,
            ndtw: 0.3,
            sdtw: 0.3 * s,
            path_length: 4.0,
            oracle_success: s,
            steps_taken: e.steps,
        },
        // STOP is Habitat's 0; an episode cut by the step limit ends on another action.
        actions: if e.stopped { vec![1, 0] } else { vec![1, 1] },
    }
}

/// Distinct lengths (37 and 61 are coprime), in no order of id: 2 m to 17 m.
fn length_m(id: u64) -> f64 {
    2.0 + ((id * 37) % 61) as f64 * 0.25
}

/// Every agent on both splits, `seeds` seeds of `episodes` episodes, each doing what `play`
/// says, with reference path lengths.
fn results(seeds: usize, episodes: u64, play: impl Fn(Agent, usize, u64) -> Ep) -> Results {
    let mut r = Results {
        scale: "fabricated".into(),
        seeds: (0..seeds as u64).collect(),
        ..Results::default()
    };
    for split in [VAL_SEEN, VAL_UNSEEN] {
        for agent in agents() {
            let per_seed = (0..seeds)
                .map(|s| (0..episodes).map(|i| line(i, play(agent, s, i))).collect())
                .collect();
            r.evals.insert((agent, split), per_seed);
        }
        let lengths = (0..episodes).map(|i| (i, length_m(i))).collect();
        r.reference_path_m.insert(split, lengths);
    }
    r
}

fn l(arm: &'static str, phase: Phase) -> Agent {
    Agent::Learned { arm, phase }
}

fn find<'r>(rows: &'r [Comparison], a: &str, b: &str, split: &str, metric: &str) -> &'r Comparison {
    rows.iter()
        .find(|c| c.a == a && c.b == b && c.split == split && c.metric == metric)
        .unwrap_or_else(|| panic!("no comparison of {a} with {b} on {split} in {metric}"))
}

fn json(rep: &Report) -> serde_json::Value {
    serde_json::from_str(&serde_json::to_string(rep).unwrap()).unwrap()
}

#[test]
fn a_baseline_that_scores_zero_like_forward_only_earns_no_support() {
    // SASRA (DAgger) solves every other episode; Seq2Seq (DAgger), Forward-Only and Random
    // none. The interval says "supports"; the conclusion must not.
    let sasra = l("sasra", Phase::Dagger);
    let rep = results(1, 40, |agent, _, i| {
        solve(agent == sasra && i.is_multiple_of(2))
    })
    .report()
    .unwrap();
    let v = json(&rep);
    for split in [VAL_SEEN, VAL_UNSEEN] {
        let c = find(&rep.claims, "sasra/dagger", "seq2seq/dagger", split, "SPL");
        assert_eq!(c.verdict, Verdict::Supports, "{c:?}");
        assert_eq!(c.b_at_blind_level, Some(true));
        assert_eq!(c.a_at_blind_level, Some(false));
        assert_eq!(c.conclusion, Conclusion::BlindLevel);
        assert_eq!(
            c.conclusion_text(),
            "cannot tell: baseline at the blind agents' level"
        );
    }
    let supports = v["claims"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["verdict"] == "supports")
        .count();
    assert_eq!(supports, 0, "every baseline is at the blind agents' level");
    let md = rep.comparisons_md();
    assert!(
        md.contains("| sasra/dagger | seq2seq/dagger | val_unseen | 1 | +0.400 [")
            && md.contains("**cannot tell: baseline at the blind agents' level**"),
        "{md}"
    );
    assert!(md.contains("Holm-Bonferroni") && md.contains("Forward-Only and Random"));
    let csv = rep.comparisons_csv();
    let row = csv
        .lines()
        .find(|r| r.contains("sasra/dagger,seq2seq/dagger,val_unseen,SPL"))
        .unwrap();
    assert!(row.contains(",supports,blind_level,false,true,"), "{row}");
    // The check itself: Seq2Seq against Forward-Only and Random, in SR and SPL.
    let check = rep
        .blind_level
        .iter()
        .find(|c| c.agent == "seq2seq/dagger" && c.split == VAL_SEEN)
        .unwrap();
    assert!(check.at_blind_level && check.against.len() == 4);

    // SASRA's side at the blind level: SASRA (teacher forcing) solves nothing, CMA (teacher
    // forcing) every other episode. The interval contradicts; the conclusion names SASRA.
    let cma = l("cma", Phase::Tf);
    let rep = results(1, 40, |agent, _, i| {
        solve(agent == cma && i.is_multiple_of(2))
    })
    .report()
    .unwrap();
    let c = find(&rep.claims, "sasra/tf", "cma/tf", VAL_SEEN, "SPL");
    assert_eq!(c.verdict, Verdict::Contradicts);
    assert_eq!(c.conclusion, Conclusion::BlindLevel);
    assert_eq!(
        c.conclusion_text(),
        "cannot tell: SASRA at the blind agents' level"
    );
}

#[test]
fn a_baseline_above_the_blind_agents_and_sasra_above_it_supports_over_seeds() {
    // Two seeds of 200 episodes. Forward-Only solves 1 in 20, Seq2Seq (DAgger) 2 in 5 (those
    // of Forward-Only among them), SASRA (DAgger) 4 in 5 (Seq2Seq's among them).
    let (sasra, seq2seq) = (l("sasra", Phase::Dagger), l("seq2seq", Phase::Dagger));
    let rep = results(2, 200, |agent, _, i| {
        solve(match agent {
            Agent::Forward => i.is_multiple_of(20),
            a if a == seq2seq => i % 5 < 2,
            a if a == sasra => i % 5 < 4,
            _ => false,
        })
    })
    .report()
    .unwrap();
    for split in [VAL_SEEN, VAL_UNSEEN] {
        let c = find(&rep.claims, "sasra/dagger", "seq2seq/dagger", split, "SPL");
        assert_eq!(
            (c.a_at_blind_level, c.b_at_blind_level),
            (Some(false), Some(false))
        );
        assert_eq!(c.verdict, Verdict::Supports);
        assert!(c.p_value < 0.001, "{c:?}");
        assert!(c.p_holm.unwrap() < 0.05, "{c:?}");
        assert_eq!(c.conclusion, Conclusion::Supports, "{c:?}");
        assert_eq!((c.seeds, c.episodes), (2, 200));
        assert!((c.difference.mean - 0.8 * 0.4).abs() < 1e-12);
    }
    let v = json(&rep);
    let row = v["claims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["a"] == "sasra/dagger" && c["b"] == "seq2seq/dagger")
        .unwrap();
    assert_eq!(row["verdict"], "supports");
    assert_eq!(row["seeds"], 2);
    for r in v["table1"].as_array().unwrap() {
        assert_eq!(r["val_seen"]["seeds"], 2, "{r}");
    }
    assert!(rep.table1_md().contains("2 seeds"));
    assert!(rep.comparisons_md().contains("| val_seen | 2 | +0.320 ["));
    // The blind agents are not checked against themselves.
    assert!(rep
        .blind_level
        .iter()
        .all(|c| c.agent != "forward" && c.agent != "random"));
}

/// Every learned agent solves the episodes i % 4 == 0; SASRA (teacher forcing) 52 more, which
/// no other solves; SASRA without SM and the direction-aware map 32 more of their own.
fn marginal(agent: Agent, _seed: usize, i: u64) -> Ep {
    let common = matches!(agent, Agent::Learned { .. }) && i.is_multiple_of(4);
    let extra = match agent {
        Agent::Learned {
            arm: "sasra",
            phase: Phase::Tf,
        } => i % 4 == 1 && i < 208,
        Agent::Learned {
            arm: "sasra-no-sm" | "sasra-dir",
            ..
        } => i % 4 == 2 && i < 128,
        _ => false,
    };
    solve(common || extra)
}

#[test]
fn holm_keeps_the_clear_claims_and_drops_the_marginal_ones_but_not_in_the_controls() {
    // 400 episodes played as `marginal` says. SASRA over SASRA without SM is then 52 against 32 discordant
    // episodes: z = 0.05 / sqrt(0.2075 / 400) = 2.2, raw p about 0.03, inside the interval's
    // "supports" but not Holm's over the family of claims. SASRA over Seq2Seq, CMA and SASRA
    // without HAD (teacher forcing) is 52 against 0: p = 2 / 2001, kept.
    let rep = results(1, 400, marginal).report().unwrap();
    for metric in ["SR", "SPL"] {
        let c = find(&rep.claims, "sasra/tf", "sasra-no-sm/tf", VAL_SEEN, metric);
        assert_eq!(c.verdict, Verdict::Supports, "{c:?}");
        assert!(c.p_value > 0.005 && c.p_value < 0.05, "{c:?}");
        assert!(c.p_holm.unwrap() > 0.05, "{c:?}");
        assert_eq!(c.conclusion, Conclusion::CannotTellAfterHolm);
        assert_eq!(c.conclusion_text(), "cannot tell after Holm");
        let kept = find(&rep.claims, "sasra/tf", "sasra-no-had/tf", VAL_SEEN, metric);
        assert_eq!(kept.conclusion, Conclusion::Supports, "{kept:?}");
    }
    for split in [VAL_SEEN, VAL_UNSEEN] {
        let c = find(&rep.claims, "sasra/tf", "seq2seq/tf", split, "SPL");
        assert_eq!(c.conclusion, Conclusion::Supports, "{c:?}");
        // DAgger lost SASRA's 52: contradicted, and clearly enough to survive Holm.
        let c = find(&rep.claims, "sasra/dagger", "sasra/tf", split, "SPL");
        assert_eq!(c.conclusion, Conclusion::Contradicts, "{c:?}");
        // The same 32-against-52 difference as a control: no correction, the verdict stands.
        let c = find(&rep.controls, "sasra-dir/tf", "sasra/tf", split, "SPL");
        assert_eq!(c.p_holm, None);
        assert_eq!(c.conclusion, Conclusion::Contradicts, "{c:?}");
    }
    let md = rep.comparisons_md();
    assert!(md.contains("**cannot tell after Holm**"), "{md}");
    assert!(md.contains(&format!("the paper's {} claims", rep.claims.len())));
    // Same inputs, same bytes.
    let again = results(1, 400, marginal).report().unwrap();
    assert_eq!(again.comparisons_csv(), rep.comparisons_csv());
    assert_eq!(again.comparisons_md(), md);
}

#[test]
fn the_timer_control_tells_a_navigator_from_a_timer() {
    // Two seeds of 60 episodes. SASRA (DAgger) stops after 4 steps a metre of reference path
    // and solves the shortest third; CMA (DAgger) always stops at step 40 and solves all;
    // Forward-Only stops after 30 to 33 steps whatever the path; Seq2Seq (DAgger) never calls
    // STOP.
    let (sasra, cma, seq2seq) = (
        l("sasra", Phase::Dagger),
        l("cma", Phase::Dagger),
        l("seq2seq", Phase::Dagger),
    );
    let rep = results(2, 60, |agent, _, i| match agent {
        a if a == sasra => Ep {
            success: length_m(i) < 2.0 + 20.0 * 0.25,
            steps: 4.0 * length_m(i),
            stopped: true,
        },
        a if a == cma => solve(true),
        a if a == seq2seq => Ep {
            stopped: false,
            ..FAIL
        },
        Agent::Forward => Ep {
            steps: 30.0 + (i % 4) as f64,
            ..FAIL
        },
        _ => FAIL,
    })
    .report()
    .unwrap();
    let tc = &rep.timer_control;
    assert!(tc.reference.contains("reference_path"));
    assert_eq!(tc.splits.len(), 2);
    let split = &tc.splits[1];
    assert_eq!(
        (split.split, split.episodes, split.seeds),
        (VAL_UNSEEN, 60, 2)
    );
    assert!(split.terciles.iter().all(|t| t.episodes == 20));
    assert_eq!(split.terciles[0].range_m, Some([2.0, 2.0 + 19.0 * 0.25]));
    let row = |key: &str| split.agents.iter().find(|r| r.agent == key).unwrap();
    assert!(
        split.agents.iter().all(|r| r.agent != "random"),
        "learned agents and Forward-Only only"
    );

    let nav = row("sasra/dagger");
    assert_eq!((nav.seeds, nav.stopped), (2, 120));
    for r in [&nav.spearman, &nav.pearson] {
        match r {
            Estimate::Defined { mean, lo, .. } => assert!(*mean > 0.999 && *lo > 0.99, "{r:?}"),
            other => panic!("{other:?}"),
        }
    }
    let sr: Vec<Option<f64>> = nav.sr_by_tercile.iter().map(Estimate::mean).collect();
    assert_eq!(sr, [Some(1.0), Some(0.0), Some(0.0)]);

    let timer = row("cma/dagger");
    match &timer.spearman {
        Estimate::Undefined { undefined } => {
            assert!(
                undefined.contains("step 40, as a timer would"),
                "{undefined}"
            )
        }
        other => panic!("a constant has no correlation: {other:?}"),
    }
    assert_eq!(timer.sr_by_tercile[2].mean(), Some(1.0));

    let never = row("seq2seq/dagger");
    assert_eq!(never.stopped, 0);
    assert_eq!(
        never.pearson,
        Estimate::undefined("0 episodes ended by STOP, fewer than 3")
    );

    match &row("forward").spearman {
        Estimate::Defined { lo, hi, .. } => assert!(*lo < 0.0 && *hi > 0.0, "{lo} {hi}"),
        other => panic!("{other:?}"),
    }

    // No NaN anywhere: an undefined correlation is a reason in JSON and CSV.
    let v = json(&rep);
    let cma_row = v["timer_control"]["splits"][0]["agents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["agent"] == "cma/dagger")
        .unwrap();
    assert!(cma_row["spearman"]["undefined"].is_string(), "{cma_row}");
    assert!(cma_row["pearson"]["undefined"].is_string(), "{cma_row}");
    let timer_json = serde_json::to_string(&rep.timer_control).unwrap();
    assert!(!timer_json.contains("null") && !timer_json.contains("NaN"));
    let csv = rep.timer_control_csv();
    assert!(csv.starts_with("split,agent,seeds,episodes,stopped,statistic,"));
    assert!(
        csv.lines()
            .any(|r| r.starts_with("val_seen,cma/dagger,2,60,120,spearman,,,,,,,\"every")),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 2 * split.agents.len() * 5);
    let md = rep.comparisons_md();
    assert!(
        md.contains("## Timer control")
            && md.contains("| sasra/dagger | 2 | 120 of 120 | +1.000 [")
    );
}

#[test]
fn an_agent_trained_at_fewer_seeds_is_compared_on_the_seeds_both_have() {
    // Seq2Seq (DAgger) evaluated at the first of two seeds only, as a scale that trains some
    // arms at one seed does; the other seed of SASRA solves nothing.
    let (sasra, seq2seq) = (l("sasra", Phase::Dagger), l("seq2seq", Phase::Dagger));
    let mut r = results(2, 100, |agent, seed, i| {
        solve(match agent {
            a if a == sasra => seed == 0 && i % 5 < 4,
            a if a == seq2seq => i % 5 < 2,
            _ => false,
        })
    });
    for split in [VAL_SEEN, VAL_UNSEEN] {
        r.evals.get_mut(&(seq2seq, split)).unwrap().truncate(1);
    }
    let rep = r.report().unwrap();
    let row = |key: &str| rep.table1.iter().find(|r| r.agent == key).unwrap();
    assert_eq!(row("sasra/dagger").val_seen.seeds, 2);
    assert_eq!(row("seq2seq/dagger").val_unseen.seeds, 1);
    assert!((row("sasra/dagger").val_seen.metrics["SR"].mean - 0.4).abs() < 1e-12);
    assert!(rep.table1_md().contains("1 to 2 seeds (each row says)"));
    let spl = find(
        &rep.claims,
        "sasra/dagger",
        "seq2seq/dagger",
        VAL_SEEN,
        "SPL",
    );
    // On seed 0 alone: 0.8 * (0.8 - 0.4), not the two-seed mean's 0.8 * (0.4 - 0.4).
    assert_eq!((spl.seeds, spl.episodes), (1, 100));
    assert!((spl.difference.mean - 0.32).abs() < 1e-12, "{spl:?}");
}

#[test]
fn a_split_whose_reference_lengths_miss_an_episode_is_refused() {
    let mut r = results(1, 10, |_, _, _| FAIL);
    r.reference_path_m.get_mut(VAL_SEEN).unwrap().remove(&3);
    let err = r.report().unwrap_err();
    assert!(
        err.contains("val_seen: episode 3 has no reference path length"),
        "{err}"
    );
}
