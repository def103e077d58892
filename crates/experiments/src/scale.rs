//! The three scales of `sasra reproduce`. Every figure says at which scale it was measured.

use sasra_episodes::Preset as BenchPreset;
use sasra_model::Preset as ModelPreset;
use sasra_protocol::{ProtocolConfig, Regime};
use serde::Serialize;

/// How large a reproduction is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Everything end to end at the tiny presets in minutes: the plumbing, not a result.
    Smoke,
    /// Both tables at one seed in under 2.5 hours on 2 cores: the paper-size benchmark, the
    /// tiny model preset, 300 training episodes, at most 6 epochs of teacher forcing and one
    /// DAgger round of 2, evaluations on 100 episodes of each validation split.
    Small,
    /// Sized to decide the paper's claims on 2 cores over several sittings: the paper-size
    /// benchmark, the quick model preset (H 128) for every model, 1,500 training episodes, at
    /// most 5 epochs of teacher forcing (early stopping on 100 val_seen episodes), one DAgger
    /// round of 500 episodes trained with the teacher-forcing data, evaluations on 300
    /// episodes of each validation split; SASRA and CMA at 2 seeds, the others at 1.
    Medium,
    /// The paper's protocol at the paper's sizes (H 512, 10,819 training episodes, 20 epochs,
    /// 3 DAgger rounds, whole validation splits), three seeds.
    Paper,
}

/// Everything a scale fixes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScaleConfig {
    pub scale: Scale,
    /// The benchmark `sasra data gen` makes: its preset and seed.
    pub bench_preset: BenchPreset,
    pub bench_seed: u64,
    /// The model sizes every learned agent is trained at.
    pub model_preset: ModelPreset,
    /// The protocol's settings (the regime is set per phase).
    pub protocol: ProtocolConfig,
    /// Each agent is evaluated on a seeded subset of this many episodes of val_seen and of
    /// val_unseen (the same episodes for every agent and seed); `None` = the whole splits.
    pub eval_episodes: Option<usize>,
    /// Training seeds when `--seeds` is not given.
    pub default_seeds: usize,
    /// The arms trained at every seed; `None`: all of them. The others are trained at the
    /// first seed only (the blind agents are evaluated at every seed).
    pub multi_seed_arms: Option<&'static [&'static str]>,
    /// Episodes evaluated side by side by a learned agent.
    pub eval_batch: usize,
    /// How the scale's encoders are pretrained (`sasra pretrain`) when they are.
    pub pretrain: PretrainScale,
    /// The wall time on this project's 2-core machine: measured, or projected and saying so.
    pub wall_time: &'static str,
}

/// `sasra pretrain`'s sizes at a scale.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PretrainScale {
    pub frames: usize,
    pub val_frames: usize,
    pub epochs: usize,
    pub batch_size: usize,
    pub lr: f64,
}

impl PretrainScale {
    /// 8,000 training frames and 1,000 held out, 8 epochs: the small and medium scales'.
    fn frames_8000() -> PretrainScale {
        PretrainScale {
            frames: 8000,
            val_frames: 1000,
            epochs: 8,
            batch_size: 32,
            lr: 1e-3,
        }
    }
}

impl Scale {
    /// The scale called `name` (smoke, small or paper).
    pub fn from_name(name: &str) -> Option<Scale> {
        match name {
            "smoke" => Some(Scale::Smoke),
            "small" => Some(Scale::Small),
            "medium" => Some(Scale::Medium),
            "paper" => Some(Scale::Paper),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Scale::Smoke => "smoke",
            Scale::Small => "small",
            Scale::Medium => "medium",
            Scale::Paper => "paper",
        }
    }

    /// What this scale runs.
    pub fn config(self) -> ScaleConfig {
        let paper = ProtocolConfig::default();
        match self {
            Scale::Smoke => ScaleConfig {
                scale: self,
                bench_preset: BenchPreset::Tiny,
                bench_seed: 0,
                model_preset: ModelPreset::Tiny,
                protocol: ProtocolConfig {
                    regime: Regime::Tf,
                    batch_size: 2,
                    max_epochs: 1,
                    patience: 1,
                    min_lr: 1e-4,
                    max_lr: 1e-3,
                    lr_cycle_epochs: 4.0,
                    grad_clip_norm: None,
                    adam_eps: sasra_model::train::ADAM_EPS,
                    dagger_rounds: 1,
                    dagger_beta: 0.75,
                    dagger_epochs: 1,
                    dagger_episodes: Some(2),
                    train_episodes: Some(4),
                    val_episodes: Some(2),
                    eval_batch: 4,
                },
                eval_episodes: Some(3),
                default_seeds: 1,
                multi_seed_arms: None,
                eval_batch: 4,
                pretrain: PretrainScale {
                    frames: 32,
                    val_frames: 16,
                    epochs: 1,
                    batch_size: 16,
                    lr: 1e-3,
                },
                wall_time: "a few minutes (measured: see docs/results.md)",
            },
            Scale::Small => ScaleConfig {
                scale: self,
                bench_preset: BenchPreset::Paper,
                bench_seed: 0,
                model_preset: ModelPreset::Tiny,
                protocol: ProtocolConfig {
                    regime: Regime::Tf,
                    batch_size: 5,
                    max_epochs: 6,
                    patience: 3,
                    min_lr: 1e-4,
                    max_lr: 1e-3,
                    lr_cycle_epochs: 4.0,
                    // As measured on 2026-12-20: clipped, burn's epsilon.
                    grad_clip_norm: Some(1.0),
                    adam_eps: 1e-5,
                    dagger_rounds: 1,
                    dagger_beta: 0.75,
                    dagger_epochs: 2,
                    dagger_episodes: Some(150),
                    train_episodes: Some(300),
                    val_episodes: Some(24),
                    eval_batch: 16,
                },
                eval_episodes: Some(100),
                default_seeds: 1,
                multi_seed_arms: None,
                eval_batch: 16,
                pretrain: PretrainScale::frames_8000(),
                wall_time: "about 2 hours at one seed (measured: see docs/results.md)",
            },
            Scale::Medium => ScaleConfig {
                scale: self,
                bench_preset: BenchPreset::Paper,
                bench_seed: 0,
                model_preset: ModelPreset::Quick,
                protocol: ProtocolConfig {
                    regime: Regime::Tf,
                    batch_size: 5,
                    max_epochs: 5,
                    patience: 2,
                    // Ten times the paper's LR (2e-6 to 1e-4) for 5 epochs instead of 20, as
                    // the quick-preset runs measured since 2026-12-20; clipped at 1 per
                    // parameter (VLN-CE does not clip; at this LR the clip keeps the first
                    // iterations' steps bounded), Adam's epsilon VLN-CE's.
                    min_lr: 1e-4,
                    max_lr: 1e-3,
                    lr_cycle_epochs: 4.0,
                    grad_clip_norm: Some(1.0),
                    adam_eps: sasra_model::train::ADAM_EPS,
                    dagger_rounds: 1,
                    dagger_beta: 0.75,
                    dagger_epochs: 1,
                    dagger_episodes: Some(500),
                    train_episodes: Some(1500),
                    val_episodes: Some(100),
                    eval_batch: 25,
                },
                eval_episodes: Some(300),
                default_seeds: 2,
                multi_seed_arms: Some(&["sasra", "cma"]),
                eval_batch: 25,
                pretrain: PretrainScale::frames_8000(),
                wall_time: "projected, not yet measured whole: about 14 hours on 2 cores (SASRA's \
                            teacher-forcing epoch over 1,500 episodes measured at 1,000 to \
                            1,100 s on 2026-12-21; see docs/results.md)",
            },
            Scale::Paper => ScaleConfig {
                scale: self,
                bench_preset: BenchPreset::Paper,
                bench_seed: 0,
                model_preset: ModelPreset::Paper,
                protocol: ProtocolConfig {
                    regime: Regime::Tf,
                    ..paper
                },
                eval_episodes: None,
                default_seeds: 3,
                multi_seed_arms: None,
                eval_batch: 16,
                pretrain: PretrainScale {
                    frames: 50_000,
                    val_frames: 5000,
                    epochs: 10,
                    batch_size: 32,
                    lr: 1e-3,
                },
                wall_time: "not run; about four months per seed of training on 2 cores (whole \
                            epochs over the 10,819 training episodes measured for Seq2Seq, 10 \
                            minutes, and CMA; SASRA's about 17 hours from a slice of it; the \
                            protocol runs up to 56 epoch-equivalents for each model)",
            },
        }
    }
}

impl ScaleConfig {
    /// The protocol for one phase: teacher forcing, or DAgger from teacher forcing's best.
    pub fn protocol_for(&self, regime: Regime) -> ProtocolConfig {
        ProtocolConfig {
            regime,
            ..self.protocol.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scale_is_valid_and_named() {
        for s in [Scale::Smoke, Scale::Small, Scale::Medium, Scale::Paper] {
            assert_eq!(Scale::from_name(s.name()), Some(s));
            let c = s.config();
            c.protocol_for(Regime::Tf).validate().unwrap();
            c.protocol_for(Regime::Dagger).validate().unwrap();
            c.bench_preset.config().validate().unwrap();
        }
        assert_eq!(Scale::from_name("huge"), None);
    }

    #[test]
    fn the_paper_scale_is_the_papers_protocol() {
        let c = Scale::Paper.config();
        assert_eq!(
            c.protocol_for(Regime::TfDagger),
            ProtocolConfig::default(),
            "the paper scale must be the protocol's (paper) defaults"
        );
        assert_eq!(c.model_preset, ModelPreset::Paper);
        assert_eq!(c.bench_preset, BenchPreset::Paper);
        assert_eq!(c.eval_episodes, None);
    }
}
