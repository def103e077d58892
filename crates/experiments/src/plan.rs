//! The agents of the paper's Tables 1 and 2, and the paper's own figures for each.

use sasra_model::{Ablation, MapPosition, ModelKind};
use sasra_protocol::Regime;
use serde::Serialize;

/// A learned model as a table row names it: a kind, and for SASRA an ablation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Arm {
    /// The directory name under `runs/` and the key in the JSON outputs.
    pub key: &'static str,
    /// As the paper's tables write it.
    pub label: &'static str,
    #[serde(skip)]
    pub kind: ModelKind,
    #[serde(skip)]
    pub ablation: Option<Ablation>,
    /// The map tokens' positional encoding (the paper's Gaussian, but for the control beyond
    /// the paper).
    #[serde(skip)]
    pub map_position: MapPosition,
    /// Trained by DAgger too (Table 1's models); the ablations of Table 2 are teacher forcing
    /// only.
    pub dagger: bool,
}

/// Every learned model, in the order `reproduce` trains them (the paper's own model first, so
/// that its figures come first; the control beyond the paper last).
pub const ARMS: [Arm; 8] = [
    Arm {
        key: "sasra",
        label: "SASRA",
        kind: ModelKind::Sasra,
        ablation: None,
        map_position: MapPosition::Gaussian,
        dagger: true,
    },
    Arm {
        key: "seq2seq",
        label: "Seq2Seq",
        kind: ModelKind::Seq2Seq,
        ablation: None,
        map_position: MapPosition::Gaussian,
        dagger: true,
    },
    Arm {
        key: "cma",
        label: "CMA",
        kind: ModelKind::Cma,
        ablation: None,
        map_position: MapPosition::Gaussian,
        dagger: true,
    },
    Arm {
        key: "sasra-no-sm",
        label: "SASRA without SM",
        kind: ModelKind::Sasra,
        ablation: Some(Ablation::NoSm),
        map_position: MapPosition::Gaussian,
        dagger: false,
    },
    Arm {
        key: "sasra-no-had",
        label: "SASRA without HAD",
        kind: ModelKind::Sasra,
        ablation: Some(Ablation::NoHad),
        map_position: MapPosition::Gaussian,
        dagger: false,
    },
    Arm {
        key: "seq2seq-sm",
        label: "Seq2Seq-SM",
        kind: ModelKind::Seq2SeqSm,
        ablation: None,
        map_position: MapPosition::Gaussian,
        dagger: true,
    },
    Arm {
        key: "cma-sm",
        label: "CMA-SM",
        kind: ModelKind::CmaSm,
        ablation: None,
        map_position: MapPosition::Gaussian,
        dagger: true,
    },
    Arm {
        key: "sasra-dir",
        label: "SASRA, direction-aware map",
        kind: ModelKind::Sasra,
        ablation: None,
        map_position: MapPosition::Directional,
        dagger: false,
    },
];

/// The arm called `key`.
pub fn arm(key: &str) -> Option<&'static Arm> {
    ARMS.iter().find(|a| a.key == key)
}

impl Arm {
    /// Its model at `preset`.
    pub fn model(
        &self,
        preset: sasra_model::Preset,
    ) -> Result<sasra_model::ModelConfig, sasra_model::ModelError> {
        Ok(sasra_model::ModelConfig {
            map_position: self.map_position,
            ..sasra_model::ModelConfig::preset(self.kind, self.ablation, preset)?
        })
    }

    /// Not a model of the paper: a control of ours, reported beside Table 1 without the
    /// paper's figures.
    pub fn beyond_paper(&self) -> bool {
        self.map_position != MapPosition::Gaussian
    }
}

/// How a learned agent was trained: teacher forcing, or DAgger rounds started from teacher
/// forcing's best checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Tf,
    Dagger,
}

impl Phase {
    /// The run directory's name and the key in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Tf => "tf",
            Phase::Dagger => "dagger",
        }
    }

    pub fn regime(self) -> Regime {
        match self {
            Phase::Tf => Regime::Tf,
            Phase::Dagger => Regime::Dagger,
        }
    }
}

/// An agent that is evaluated: a blind one, or an arm trained by a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Agent {
    Random,
    Forward,
    Learned { arm: &'static str, phase: Phase },
}

impl Agent {
    /// The path of its evaluations under `eval/`, and its key in the outputs:
    /// `random`, `forward`, `sasra/dagger`.
    pub fn key(self) -> String {
        match self {
            Agent::Random => "random".into(),
            Agent::Forward => "forward".into(),
            Agent::Learned { arm, phase } => format!("{arm}/{}", phase.name()),
        }
    }

    /// As a table writes it.
    pub fn label(self) -> String {
        match self {
            Agent::Random => "Random".into(),
            Agent::Forward => "Forward-Only".into(),
            Agent::Learned { arm: key, phase } => {
                let label = arm(key).map_or(key, |a| a.label);
                match phase {
                    Phase::Tf => format!("{label} (teacher forcing)"),
                    Phase::Dagger => format!("{label} (DAgger)"),
                }
            }
        }
    }
}

/// Every agent `reproduce` evaluates on both splits: the blind two, then each arm's phases.
pub fn agents() -> Vec<Agent> {
    let mut out = vec![Agent::Random, Agent::Forward];
    for a in &ARMS {
        out.push(Agent::Learned {
            arm: a.key,
            phase: Phase::Tf,
        });
        if a.dagger {
            out.push(Agent::Learned {
                arm: a.key,
                phase: Phase::Dagger,
            });
        }
    }
    out
}

/// The metrics of the paper's tables, in their column order (plus OS, which VLN-CE reports).
pub const METRICS: [Metric; 6] = [
    Metric::Sr,
    Metric::Spl,
    Metric::Ndtw,
    Metric::Tl,
    Metric::Ne,
    Metric::Os,
];

/// One of VLN-CE's per-episode metrics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Metric {
    #[serde(rename = "SR")]
    Sr,
    #[serde(rename = "SPL")]
    Spl,
    #[serde(rename = "nDTW")]
    Ndtw,
    #[serde(rename = "TL")]
    Tl,
    #[serde(rename = "NE")]
    Ne,
    #[serde(rename = "OS")]
    Os,
}

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::Sr => "SR",
            Metric::Spl => "SPL",
            Metric::Ndtw => "nDTW",
            Metric::Tl => "TL",
            Metric::Ne => "NE",
            Metric::Os => "OS",
        }
    }

    /// Its value for one evaluated episode.
    pub fn of(self, e: &sasra_eval::EpisodeLine) -> f64 {
        match self {
            Metric::Sr => e.metrics.success,
            Metric::Spl => e.metrics.spl,
            Metric::Ndtw => e.metrics.ndtw,
            Metric::Tl => e.metrics.path_length,
            Metric::Ne => e.metrics.distance_to_goal,
            Metric::Os => e.metrics.oracle_success,
        }
    }

    /// Whether larger is better (TL and NE are lower-is-better).
    pub fn higher_is_better(self) -> bool {
        !matches!(self, Metric::Tl | Metric::Ne)
    }
}

/// The paper's figures for one row and split: SR, SPL, nDTW, TL, NE (it reports no OS).
pub type PaperFigures = [f64; 5];

/// Table 1 of the paper: (agent, val_seen, val_unseen).
pub fn paper_table1(agent: Agent) -> Option<(PaperFigures, PaperFigures)> {
    let f = match agent {
        Agent::Random => (
            [0.02, 0.02, 0.28, 3.54, 10.20],
            [0.03, 0.02, 0.30, 3.74, 9.51],
        ),
        Agent::Forward => (
            [0.04, 0.04, 0.33, 3.83, 9.56],
            [0.03, 0.02, 0.30, 3.71, 10.34],
        ),
        Agent::Learned { arm, phase } => match (arm, phase) {
            ("seq2seq", Phase::Tf) => (
                [0.25, 0.24, 0.47, 8.15, 8.49],
                [0.17, 0.16, 0.43, 7.55, 8.91],
            ),
            ("seq2seq", Phase::Dagger) => (
                [0.32, 0.31, 0.51, 8.49, 7.61],
                [0.19, 0.17, 0.43, 7.78, 8.69],
            ),
            ("seq2seq-sm", Phase::Tf) => (
                [0.26, 0.25, 0.48, 7.92, 8.13],
                [0.16, 0.15, 0.41, 7.54, 9.14],
            ),
            ("seq2seq-sm", Phase::Dagger) => (
                [0.30, 0.28, 0.49, 8.58, 7.98],
                [0.19, 0.17, 0.43, 7.69, 8.98],
            ),
            ("cma", Phase::Tf) => (
                [0.24, 0.23, 0.47, 7.94, 8.69],
                [0.19, 0.18, 0.44, 6.96, 8.52],
            ),
            ("cma", Phase::Dagger) => (
                [0.28, 0.26, 0.49, 8.43, 8.12],
                [0.20, 0.18, 0.44, 7.67, 8.72],
            ),
            ("cma-sm", Phase::Tf) => (
                [0.27, 0.25, 0.48, 8.44, 8.25],
                [0.18, 0.16, 0.44, 7.52, 8.73],
            ),
            ("cma-sm", Phase::Dagger) => (
                [0.29, 0.28, 0.49, 8.49, 7.79],
                [0.19, 0.18, 0.43, 7.70, 8.92],
            ),
            ("sasra", Phase::Tf) => (
                [0.27, 0.25, 0.46, 8.84, 8.48],
                [0.22, 0.21, 0.44, 8.05, 8.75],
            ),
            ("sasra", Phase::Dagger) => (
                [0.36, 0.34, 0.53, 8.89, 7.17],
                [0.24, 0.22, 0.47, 7.89, 8.32],
            ),
            _ => return None,
        },
    };
    Some(f)
}

/// Table 2 of the paper (val_seen): its rows in order, with which parts each has
/// (SM, HAD, DA), the agent of ours that is that row, and the paper's figures.
pub fn paper_table2() -> [(usize, [bool; 3], Agent, PaperFigures); 4] {
    let l = |arm, phase| Agent::Learned { arm, phase };
    [
        (
            1,
            [true, false, false],
            l("sasra-no-had", Phase::Tf),
            [0.22, 0.20, 0.41, 11.07, 9.09],
        ),
        (
            2,
            [false, true, false],
            l("sasra-no-sm", Phase::Tf),
            [0.23, 0.22, 0.42, 8.30, 8.78],
        ),
        (
            3,
            [true, true, false],
            l("sasra", Phase::Tf),
            [0.27, 0.25, 0.46, 8.84, 8.48],
        ),
        (
            4,
            [true, true, true],
            l("sasra", Phase::Dagger),
            [0.36, 0.34, 0.54, 9.19, 7.03],
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_row_is_an_agent_we_evaluate() {
        let all = agents();
        assert_eq!(
            all.len(),
            2 + 5 * 2 + 2 + 1,
            "blind, five models x two regimes, two ablations, the direction-aware control"
        );
        for a in &all {
            if !matches!(
                a,
                Agent::Learned {
                    arm: "sasra-no-sm" | "sasra-no-had" | "sasra-dir",
                    ..
                }
            ) {
                assert!(
                    paper_table1(*a).is_some(),
                    "{} has no Table 1 figures",
                    a.key()
                );
            }
        }
        for (_, _, agent, _) in paper_table2() {
            assert!(all.contains(&agent), "{} is not evaluated", agent.key());
        }
        for a in &ARMS {
            assert_eq!(arm(a.key), Some(a));
            let cfg = a.model(sasra_model::Preset::Tiny).unwrap();
            assert_eq!(cfg.kind, a.kind);
            assert_eq!(cfg.map_position, a.map_position);
        }
    }
}
