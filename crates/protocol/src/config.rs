//! What a run is: the protocol's settings (SPEC section 9, the paper's section 4), and the
//! resolved configuration written into the run directory before any work starts, against
//! which a re-run of the same command is checked.

use sasra_env::EnvConfig;
use sasra_map::MapConfig;
use sasra_model::ModelConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::ProtocolError;

/// Which training regime a run follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// Teacher forcing with early stopping, then DAgger rounds from its best checkpoint (the
    /// paper's DAgger models).
    TfDagger,
    /// Teacher forcing with early stopping only (the paper's teacher-forcing rows).
    Tf,
    /// DAgger rounds from a given checkpoint.
    Dagger,
}

impl Regime {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Regime::TfDagger => "tf-dagger",
            Regime::Tf => "tf",
            Regime::Dagger => "dagger",
        }
    }

    /// Parses [`Regime::name`].
    ///
    /// # Errors
    /// An unknown name.
    pub fn from_name(name: &str) -> Result<Regime, ProtocolError> {
        match name {
            "tf-dagger" => Ok(Regime::TfDagger),
            "tf" => Ok(Regime::Tf),
            "dagger" => Ok(Regime::Dagger),
            other => Err(ProtocolError::Options {
                field: "regime",
                problem: format!("`{other}`: expected tf-dagger, tf or dagger"),
            }),
        }
    }
}

/// The protocol's settings; every default is the paper's where it gives one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolConfig {
    pub regime: Regime,
    /// Whole episodes per training step (VLN-CE: 5).
    pub batch_size: usize,
    /// Teacher forcing: at most this many epochs (paper: 20).
    pub max_epochs: usize,
    /// Teacher forcing stops after this many epochs without a better val_seen SPL (SR breaks
    /// ties). The paper says "early stopping" without a patience.
    pub patience: usize,
    /// The triangular cyclical LR's bounds (paper: 2e-6 and 1e-4).
    pub min_lr: f64,
    pub max_lr: f64,
    /// Epochs per whole LR cycle (low, high, low); the paper varies it "over a range of
    /// epochs" without a number.
    pub lr_cycle_epochs: f64,
    /// Per-parameter gradient clipping (L2 norm); `None` disables it (VLN-CE does not clip).
    pub grad_clip_norm: Option<f32>,
    /// Adam's epsilon (VLN-CE's, torch's default: 1e-8).
    pub adam_eps: f32,
    /// DAgger rounds N (paper: 3).
    pub dagger_rounds: usize,
    /// Round n executes the expert's action with probability `dagger_beta^n` (paper: 0.75).
    pub dagger_beta: f64,
    /// Epochs over the aggregated store per round (paper: 4).
    pub dagger_epochs: usize,
    /// Episodes collected per round (a seeded draw from the training episodes each round);
    /// `None` = every training episode.
    pub dagger_episodes: Option<usize>,
    /// Train on a seeded subset of this many train episodes; `None` = all.
    pub train_episodes: Option<usize>,
    /// Validate on a seeded subset of this many val_seen episodes; `None` = all.
    pub val_episodes: Option<usize>,
    /// Episodes stepped together by validation (part of the evaluation's identity).
    pub eval_batch: usize,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        ProtocolConfig {
            regime: Regime::TfDagger,
            batch_size: 5,
            max_epochs: 20,
            patience: 4,
            min_lr: 2e-6,
            max_lr: 1e-4,
            lr_cycle_epochs: 4.0,
            grad_clip_norm: None,
            adam_eps: sasra_model::train::ADAM_EPS,
            dagger_rounds: 3,
            dagger_beta: 0.75,
            dagger_epochs: 4,
            dagger_episodes: None,
            train_episodes: None,
            val_episodes: None,
            eval_batch: 16,
        }
    }
}

impl ProtocolConfig {
    /// Checks every field; the error names the first bad one.
    ///
    /// # Errors
    /// [`ProtocolError::Options`] naming the field.
    pub fn validate(&self) -> Result<(), ProtocolError> {
        let bad = |field: &'static str, problem: &str| {
            Err(ProtocolError::Options {
                field,
                problem: problem.to_owned(),
            })
        };
        if self.batch_size == 0 {
            return bad("batch_size", "must be at least 1");
        }
        if self.max_epochs == 0 && self.regime != Regime::Dagger {
            return bad("max_epochs", "must be at least 1");
        }
        if self.patience == 0 {
            return bad("patience", "must be at least 1");
        }
        if !(self.min_lr.is_finite() && self.min_lr > 0.0) {
            return bad("min_lr", "must be a positive number");
        }
        if !(self.max_lr.is_finite() && self.max_lr >= self.min_lr) {
            return bad("max_lr", "must be a number at least min_lr");
        }
        if !(self.lr_cycle_epochs.is_finite() && self.lr_cycle_epochs > 0.0) {
            return bad("lr_cycle_epochs", "must be positive");
        }
        if !(self.adam_eps.is_finite() && self.adam_eps > 0.0) {
            return bad("adam_eps", "must be a positive number");
        }
        if self
            .grad_clip_norm
            .is_some_and(|n| !(n.is_finite() && n > 0.0))
        {
            return bad("grad_clip_norm", "must be a positive number (or none)");
        }
        if !(self.dagger_beta > 0.0 && self.dagger_beta < 1.0) {
            return bad("dagger_beta", "must be in (0, 1)");
        }
        if self.regime == Regime::Dagger && self.dagger_rounds == 0 {
            return bad("dagger_rounds", "the dagger regime needs at least 1 round");
        }
        if self.dagger_rounds > 0 && self.dagger_epochs == 0 {
            return bad("dagger_epochs", "must be at least 1");
        }
        for (field, v) in [
            ("dagger_episodes", self.dagger_episodes),
            ("train_episodes", self.train_episodes),
            ("val_episodes", self.val_episodes),
        ] {
            if v == Some(0) {
                return bad(field, "must be at least 1");
            }
        }
        if self.eval_batch == 0 {
            return bad("eval_batch", "must be at least 1");
        }
        Ok(())
    }

    /// DAgger rounds this regime runs.
    pub fn rounds(&self) -> usize {
        match self.regime {
            Regime::Tf => 0,
            Regime::TfDagger | Regime::Dagger => self.dagger_rounds,
        }
    }

    /// The LR at `epochs` (fractional epochs since the run began): triangular between
    /// `min_lr` and `max_lr`, starting low, with a whole cycle every `lr_cycle_epochs`.
    pub fn lr_at(&self, epochs: f64) -> f64 {
        let half = self.lr_cycle_epochs / 2.0;
        let pos = (epochs / half) % 2.0;
        let x = if pos <= 1.0 { pos } else { 2.0 - pos };
        self.min_lr + (self.max_lr - self.min_lr) * x
    }
}

/// Content hashes of the benchmark files a run reads.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BenchIdentity {
    /// FNV-1a 64 (hex) of `train/train.json.gz`, `train/train_gt.json.gz`,
    /// `val_seen/val_seen.json.gz`, `val_seen/val_seen_gt.json.gz`, in that order.
    pub train: String,
    pub train_gt: String,
    pub val_seen: String,
    pub val_seen_gt: String,
}

/// Everything that decides what a run computes: written as `run.json` before any work, and a
/// re-run with anything different is refused.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub model: ModelConfig,
    pub map: MapConfig,
    pub env: EnvConfig,
    pub protocol: ProtocolConfig,
    pub seed: u64,
    pub benchmark: BenchIdentity,
    /// FNV-1a 64 of the frozen backbones' weights file.
    pub backbones: String,
    /// FNV-1a 64 of the word-embedding table, when one is loaded.
    pub word_embeddings: Option<String>,
    /// FNV-1a 64 of the checkpoint DAgger starts from (the `dagger` regime).
    pub start_checkpoint: Option<String>,
    /// Shards of the training step (results are fixed for a given shard count).
    pub shards: usize,
}

/// Checks that `now` equals `stored`; the error names the first field that differs (as a
/// dotted path, `protocol.batch_size`) with both values.
///
/// # Errors
/// [`ProtocolError::Mismatch`].
pub fn check_same(
    path: &Path,
    what: &str,
    stored: &serde_json::Value,
    now: &serde_json::Value,
) -> Result<(), ProtocolError> {
    match first_difference(stored, now, String::new()) {
        None => Ok(()),
        Some((field, was, is)) => Err(ProtocolError::Mismatch {
            path: path.to_path_buf(),
            what: what.to_owned(),
            field,
            stored: was,
            now: is,
        }),
    }
}

pub(crate) fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    at: String,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let field = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                let none = Value::Null;
                first_difference(x.get(k).unwrap_or(&none), y.get(k).unwrap_or(&none), field)
            })
        }
        _ if a == b => None,
        _ => Some((at, a.to_string(), b.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn names_the_first_differing_field_with_both_values() {
        let a = json!({"protocol": {"batch_size": 5, "patience": 4}, "seed": 0});
        let b = json!({"protocol": {"batch_size": 8, "patience": 4}, "seed": 0});
        let e = check_same(Path::new("run.json"), "run", &a, &b).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("protocol.batch_size"), "{text}");
        assert!(text.contains('5') && text.contains('8'), "{text}");
        assert!(check_same(Path::new("run.json"), "run", &a, &a).is_ok());
    }

    #[test]
    fn the_triangular_lr_starts_low_peaks_at_half_a_cycle_and_returns() {
        let p = ProtocolConfig::default();
        assert_eq!(p.lr_at(0.0), 2e-6);
        assert!((p.lr_at(2.0) - 1e-4).abs() < 1e-12);
        assert!((p.lr_at(4.0) - 2e-6).abs() < 1e-12);
        assert!((p.lr_at(1.0) - (2e-6 + 1e-4) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let p = ProtocolConfig {
            dagger_beta: 1.0,
            ..ProtocolConfig::default()
        };
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("dagger_beta"));
    }
}
