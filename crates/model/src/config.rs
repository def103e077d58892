//! What a model is: its kind, ablation, sizes and presets (SPEC sections 7 and 8).

use serde::{Deserialize, Serialize};

use crate::ModelError;

/// The spatial grid of the RGB backbone's features, `H_r = W_r` (paper section 3.2: 7 x 7).
pub const RGB_GRID: usize = 7;
/// The spatial grid of the depth backbone's features, `H_d = W_d` (paper section 3.2: 4 x 4).
pub const DEPTH_GRID: usize = 4;
/// Previous-action vocabulary: 0 = start of the episode, `1 + a` for action `a`.
pub const PREV_ACTION_VOCAB: usize = 5;

/// Which agent (SPEC sections 7 and 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ModelKind {
    /// The SASRA agent (paper section 3).
    #[default]
    #[serde(rename = "sasra")]
    Sasra,
    /// VLN-CE's Seq2Seq baseline.
    #[serde(rename = "seq2seq")]
    Seq2Seq,
    /// VLN-CE's cross-modal attention baseline.
    #[serde(rename = "cma")]
    Cma,
    /// Seq2Seq plus the semantic-map tokens (one self-attention block, average pooled).
    #[serde(rename = "seq2seq-sm")]
    Seq2SeqSm,
    /// CMA plus the semantic-map tokens (one self-attention block, average pooled).
    #[serde(rename = "cma-sm")]
    CmaSm,
}

impl ModelKind {
    /// Every kind, in the order of the paper's Table 1.
    pub const ALL: [ModelKind; 5] = [
        ModelKind::Seq2Seq,
        ModelKind::Cma,
        ModelKind::Seq2SeqSm,
        ModelKind::CmaSm,
        ModelKind::Sasra,
    ];

    /// The command-line / config name: "sasra", "seq2seq", "cma", "seq2seq-sm", "cma-sm".
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Sasra => "sasra",
            ModelKind::Seq2Seq => "seq2seq",
            ModelKind::Cma => "cma",
            ModelKind::Seq2SeqSm => "seq2seq-sm",
            ModelKind::CmaSm => "cma-sm",
        }
    }

    /// Parses [`ModelKind::name`].
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| ModelError::UnknownName {
                what: "model kind",
                name: name.to_string(),
                expected: "sasra, seq2seq, cma, seq2seq-sm, cma-sm",
            })
    }

    /// Whether the model reads the semantic map.
    pub fn uses_map(self) -> bool {
        matches!(
            self,
            ModelKind::Sasra | ModelKind::Seq2SeqSm | ModelKind::CmaSm
        )
    }
}

/// SASRA ablations (paper Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ablation {
    /// Without the semantic map: no SLAM-T, `V_e` is the RGBD part only.
    #[serde(rename = "no-sm")]
    NoSm,
    /// Without the hybrid action decoder: a plain GRU -> linear decoder.
    #[serde(rename = "no-had")]
    NoHad,
}

impl Ablation {
    /// The name: "no-sm", "no-had".
    pub fn name(self) -> &'static str {
        match self {
            Ablation::NoSm => "no-sm",
            Ablation::NoHad => "no-had",
        }
    }

    /// Parses [`Ablation::name`].
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        match name {
            "no-sm" => Ok(Ablation::NoSm),
            "no-had" => Ok(Ablation::NoHad),
            _ => Err(ModelError::UnknownName {
                what: "ablation",
                name: name.to_string(),
                expected: "no-sm, no-had",
            }),
        }
    }
}

/// Model sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preset {
    /// For tests: H = 32, 64 x 64 images.
    #[serde(rename = "tiny")]
    Tiny,
    /// The CPU benchmark: H = 128, 112 x 112 images (batch 8 x 20 steps, 400 map tokens).
    #[serde(rename = "quick")]
    Quick,
    /// The paper's sizes: H = 512, 4 heads, feed-forward 1024, RGB 224 and depth 256.
    #[serde(rename = "paper")]
    Paper,
}

impl Preset {
    /// The name: "tiny", "quick", "paper".
    pub fn name(self) -> &'static str {
        match self {
            Preset::Tiny => "tiny",
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        }
    }

    /// Parses [`Preset::name`].
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        match name {
            "tiny" => Ok(Preset::Tiny),
            "quick" => Ok(Preset::Quick),
            "paper" => Ok(Preset::Paper),
            _ => Err(ModelError::UnknownName {
                what: "preset",
                name: name.to_string(),
                expected: "tiny, quick, paper",
            }),
        }
    }
}

/// How the map tokens are told apart by position (SLAM-T and the SM baselines' map block).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum MapPosition {
    /// The paper's Gaussian positional encoding (eq. 2): a function of a token's distance from
    /// the agent only. With self-attention and mean pooling after it, the map branch cannot
    /// tell a map from its left-right mirror (a sofa on the left from one on the right).
    #[default]
    #[serde(rename = "gaussian")]
    Gaussian,
    /// Beyond the paper: the Gaussian plus a learned 2D encoding (a row and a column embedding
    /// per token, as the RGBD branch has), so the map branch can tell left from right and
    /// ahead from behind.
    #[serde(rename = "directional")]
    Directional,
}

impl MapPosition {
    /// The name: "gaussian", "directional".
    pub fn name(self) -> &'static str {
        match self {
            MapPosition::Gaussian => "gaussian",
            MapPosition::Directional => "directional",
        }
    }

    /// Parses [`MapPosition::name`].
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        match name {
            "gaussian" => Ok(MapPosition::Gaussian),
            "directional" => Ok(MapPosition::Directional),
            _ => Err(ModelError::UnknownName {
                what: "map position encoding",
                name: name.to_string(),
                expected: "gaussian, directional",
            }),
        }
    }
}

/// The frozen visual backbones (SPEC section 7, "Backbones").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum BackboneKind {
    /// Small strided CNNs (three 3x3 stride-2 convs + ReLU, then adaptive average pooling to the
    /// 7 x 7 RGB and 4 x 4 depth grids). Random (seeded) unless loaded.
    #[default]
    #[serde(rename = "small-cnn")]
    SmallCnn,
    /// torchvision's ResNet-50 for RGB (2048 x 7 x 7 at 224 px) and a ResNet-50 on depth with a
    /// 1x1 compression conv to `depth_channels` (DD-PPO-like), loading converted weights from
    /// safetensors. Random (seeded) unless loaded.
    #[serde(rename = "resnet50")]
    ResNet50,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// The whole description of a model; `config.json` beside every checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// Which agent.
    pub kind: ModelKind,
    /// A SASRA ablation, or none (SASRA only).
    pub ablation: Option<Ablation>,
    /// Hidden size H of every transformer block and of the recurrent state (paper: 512).
    pub hidden: usize,
    /// Attention heads in every multi-head attention (paper: 4). Must divide `hidden`.
    pub heads: usize,
    /// Inner size of the position-wise feed-forward blocks (paper: 1024).
    pub ff: usize,
    /// Self-attention layers of the language encoder transformer.
    pub language_layers: usize,
    /// Self-attention layers over the map tokens in SLAM-T (and the SM baselines' map block).
    pub map_layers: usize,
    /// Self-attention layers over the 16 RGBD tokens.
    pub rgbd_layers: usize,
    /// Transformer decoder layers of the hybrid action decoder.
    pub decoder_layers: usize,
    /// Dropout of every transformer block (attention weights, residual paths); 0 disables it.
    pub dropout: f64,
    /// Instruction vocabulary size (VLN-CE R2R: 2504; 0 = PAD, 1 = UNK).
    pub vocab_size: usize,
    /// Word embedding size (GloVe: 50).
    pub word_embed_dim: usize,
    /// Keep the word embeddings out of the optimizer (VLN-CE freezes its GloVe table).
    pub freeze_word_embeddings: bool,
    /// Longest instruction in tokens (VLN-CE: 200). Token 0 is padding and is masked.
    pub max_instruction_tokens: usize,
    /// Channels per map token: 40 mpcat40 classes (multi-hot) + 1 free space.
    pub map_channels: usize,
    /// Map tokens per side (r / 2 = 20): the map input has `map_tokens_per_side^2` tokens.
    pub map_tokens_per_side: usize,
    /// Map cells per token side (the 2r x 2r = 80 x 80 cell crop pooled by 4).
    pub map_cells_per_token: usize,
    /// Width `w` of the Gaussian positional encoding, in cells (paper: r / 2 = 20).
    pub gpe_width_cells: f32,
    /// Output scale `b` of the Gaussian positional encoding; `None` picks `b` so that the
    /// Gaussian is 1 at the agent (`b^2 = sqrt(2 pi w^2)`).
    pub gpe_scale_b: Option<f32>,
    /// The map tokens' positional encoding: the paper's Gaussian, or Gaussian + learned 2D.
    pub map_position: MapPosition,
    /// RGB image side in pixels (square, HWC RGB8).
    pub rgb_size_px: usize,
    /// Depth image side in pixels (square, normalised 0..1).
    pub depth_size_px: usize,
    /// The frozen backbones.
    pub backbone: BackboneKind,
    /// Channels of the RGB backbone's 7 x 7 features, `C_r` (ResNet-50: 2048).
    pub rgb_channels: usize,
    /// Channels of the depth backbone's 4 x 4 features, `C_d` (DD-PPO: 128).
    pub depth_channels: usize,
    /// Output channels of the 1x1 conv that reduces the RGB features before early fusion.
    pub rgb_reduce_channels: usize,
    /// Number of actions (VLN-CE: 4 = STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT).
    pub num_actions: usize,
    /// Size of the previous-action embedding (VLN-CE: 32).
    pub prev_action_embed_dim: usize,
    /// Whether Seq2Seq (and Seq2Seq-SM) reads an embedding of the previous action
    /// (VLN-CE's `MODEL.SEQ2SEQ.use_prev_action`, False by default, and so in our Seq2Seq
    /// presets). CMA and SASRA always read it, as VLN-CE's CMA and the paper's decoder do.
    /// Absent from `config.json` when true, so that files written before the option (whose
    /// Seq2Seq read it) load as they were trained.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub use_prev_action: bool,
    /// Loss weight of an inflection step (VLN-CE: 3.2).
    pub inflection_weight: f32,
    /// Longest episode in steps (the decoder's positional encoding table; VLN-CE caps at 500).
    pub max_steps: usize,
    /// Training forward: how many (episode, step) samples the state-independent branches
    /// (SLAM-T, RGBD) process at once. Larger chunks make larger attention tensors.
    pub branch_chunk: usize,
    /// VLN-CE's progress monitor (`MODEL.PROGRESS_MONITOR.use`; cma and cma-sm only): a
    /// linear `H -> 1` on GRU2's output, tanh, regressed on the progress `(d_0 - d_t) / d_0`
    /// of each step with weight [`crate::loss::PROGRESS_MONITOR_ALPHA`] beside the action
    /// loss. Off by default, and then absent from `config.json`, so that files written before
    /// the option read and write the same bytes.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub progress_monitor: bool,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self::preset(ModelKind::Sasra, None, Preset::Paper)
            .unwrap_or_else(|_| unreachable!("the paper preset without ablation is valid"))
    }
}

impl ModelConfig {
    /// The preset sizes for a kind and ablation; errors when an ablation is given for a
    /// baseline.
    pub fn preset(
        kind: ModelKind,
        ablation: Option<Ablation>,
        preset: Preset,
    ) -> Result<Self, ModelError> {
        let base = Self {
            kind,
            ablation,
            hidden: 512,
            heads: 4,
            ff: 1024,
            language_layers: 2,
            map_layers: 1,
            rgbd_layers: 1,
            decoder_layers: 1,
            dropout: 0.1,
            vocab_size: 2504,
            word_embed_dim: 50,
            freeze_word_embeddings: false,
            max_instruction_tokens: 200,
            map_channels: 41,
            map_tokens_per_side: 20,
            map_cells_per_token: 4,
            gpe_width_cells: 20.0,
            gpe_scale_b: None,
            map_position: MapPosition::Gaussian,
            rgb_size_px: 224,
            depth_size_px: 256,
            backbone: BackboneKind::SmallCnn,
            rgb_channels: 256,
            depth_channels: 128,
            rgb_reduce_channels: 128,
            num_actions: 4,
            prev_action_embed_dim: 32,
            use_prev_action: !matches!(kind, ModelKind::Seq2Seq | ModelKind::Seq2SeqSm),
            inflection_weight: 3.2,
            max_steps: 512,
            branch_chunk: 8,
            progress_monitor: false,
        };
        let cfg = match preset {
            Preset::Paper => base,
            Preset::Quick => Self {
                hidden: 128,
                ff: 256,
                language_layers: 1,
                dropout: 0.0,
                rgb_size_px: 112,
                depth_size_px: 112,
                rgb_channels: 64,
                depth_channels: 32,
                rgb_reduce_channels: 32,
                ..base
            },
            Preset::Tiny => Self {
                hidden: 32,
                heads: 2,
                ff: 64,
                language_layers: 1,
                dropout: 0.0,
                rgb_size_px: 64,
                depth_size_px: 64,
                rgb_channels: 16,
                depth_channels: 8,
                rgb_reduce_channels: 8,
                prev_action_embed_dim: 8,
                ..base
            },
        };
        cfg.validate()?;
        Ok(cfg)
    }

    /// Number of map tokens, `map_tokens_per_side^2`.
    pub fn map_tokens(&self) -> usize {
        self.map_tokens_per_side * self.map_tokens_per_side
    }

    /// Whether this model reads the semantic map (SASRA without `no-sm`, and the SM baselines).
    pub fn uses_map(&self) -> bool {
        self.kind.uses_map() && self.ablation != Some(Ablation::NoSm)
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive: [(&'static str, usize); 17] = [
            ("hidden", self.hidden),
            ("heads", self.heads),
            ("ff", self.ff),
            ("vocab_size", self.vocab_size),
            ("word_embed_dim", self.word_embed_dim),
            ("max_instruction_tokens", self.max_instruction_tokens),
            ("map_channels", self.map_channels),
            ("map_tokens_per_side", self.map_tokens_per_side),
            ("map_cells_per_token", self.map_cells_per_token),
            ("rgb_size_px", self.rgb_size_px),
            ("depth_size_px", self.depth_size_px),
            ("rgb_channels", self.rgb_channels),
            ("depth_channels", self.depth_channels),
            ("rgb_reduce_channels", self.rgb_reduce_channels),
            ("prev_action_embed_dim", self.prev_action_embed_dim),
            ("max_steps", self.max_steps),
            ("branch_chunk", self.branch_chunk),
        ];
        for (field, value) in positive {
            if value == 0 {
                return Err(ModelError::config(field, "must be at least 1"));
            }
        }
        if !self.hidden.is_multiple_of(self.heads) {
            return Err(ModelError::config(
                "heads",
                format!(
                    "{} heads do not divide hidden = {}",
                    self.heads, self.hidden
                ),
            ));
        }
        if !self.hidden.is_multiple_of(4) {
            return Err(ModelError::config(
                "hidden",
                format!(
                    "{} is not a multiple of 4 (the baselines split it)",
                    self.hidden
                ),
            ));
        }
        if self.num_actions != 4 {
            return Err(ModelError::config(
                "num_actions",
                format!("{} (VLN-CE has 4 actions)", self.num_actions),
            ));
        }
        if self.vocab_size < 2 {
            return Err(ModelError::config(
                "vocab_size",
                "needs PAD (0) and UNK (1)",
            ));
        }
        if self.ablation.is_some() && self.kind != ModelKind::Sasra {
            return Err(ModelError::config(
                "ablation",
                format!("ablations apply to sasra only, not {}", self.kind.name()),
            ));
        }
        if self.map_position != MapPosition::Gaussian && !self.uses_map() {
            return Err(ModelError::config(
                "map_position",
                format!(
                    "{} needs a model that reads the map ({}{} does not)",
                    self.map_position.name(),
                    self.kind.name(),
                    self.ablation
                        .map_or(String::new(), |a| format!(" {}", a.name()))
                ),
            ));
        }
        if self.progress_monitor && !matches!(self.kind, ModelKind::Cma | ModelKind::CmaSm) {
            return Err(ModelError::config(
                "progress_monitor",
                format!(
                    "VLN-CE's progress monitor is built for cma and cma-sm only, not {}",
                    self.kind.name()
                ),
            ));
        }
        if !self.use_prev_action && !matches!(self.kind, ModelKind::Seq2Seq | ModelKind::Seq2SeqSm)
        {
            return Err(ModelError::config(
                "use_prev_action",
                format!(
                    "only seq2seq and seq2seq-sm can go without the previous action (VLN-CE's CMA and the paper's decoder read it), not {}",
                    self.kind.name()
                ),
            ));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ModelError::config("dropout", "must be in [0, 1)"));
        }
        if !(self.gpe_width_cells.is_finite() && self.gpe_width_cells > 0.0) {
            return Err(ModelError::config("gpe_width_cells", "must be positive"));
        }
        if let Some(b) = self.gpe_scale_b {
            if !(b.is_finite() && b > 0.0) {
                return Err(ModelError::config("gpe_scale_b", "must be positive"));
            }
        }
        if !(self.inflection_weight.is_finite() && self.inflection_weight > 0.0) {
            return Err(ModelError::config("inflection_weight", "must be positive"));
        }
        let min_px = if self.backbone == BackboneKind::ResNet50 {
            32
        } else {
            8
        };
        if self.rgb_size_px < min_px {
            return Err(ModelError::config(
                "rgb_size_px",
                format!("at least {min_px} px for this backbone"),
            ));
        }
        if self.depth_size_px < min_px {
            return Err(ModelError::config(
                "depth_size_px",
                format!("at least {min_px} px for this backbone"),
            ));
        }
        if self.backbone == BackboneKind::ResNet50 && self.rgb_channels != 2048 {
            return Err(ModelError::config(
                "rgb_channels",
                "must be 2048 with the resnet50 backbone",
            ));
        }
        Ok(())
    }

    /// Builds the model on `device` with parameters drawn from `seed` (see [`crate::Model`]).
    pub fn init(
        &self,
        device: &burn::tensor::Device,
        seed: u64,
    ) -> Result<crate::Model, ModelError> {
        crate::Model::new(self, device, seed)
    }

    /// The number of trainable parameters (the frozen backbones and a frozen word-embedding
    /// table excluded).
    pub fn num_trainable_params(&self) -> Result<usize, ModelError> {
        Ok(self.init(&crate::backend::cpu(), 0)?.num_trainable_params())
    }

    /// The Gaussian positional encoding's input, `F(d)` per map token (paper eq. 2):
    /// `F = b^2 / sqrt(2 pi w^2) * exp(-d^2 / (2 w^2))`, `d` the distance in cells from the
    /// agent (the map centre) to the token's centre, `w = gpe_width_cells`. Token index is
    /// `row * map_tokens_per_side + col`.
    pub fn gpe_values(&self) -> Vec<f32> {
        let n = self.map_tokens_per_side;
        let cells = self.map_cells_per_token as f32;
        let centre = n as f32 * cells / 2.0;
        let w = self.gpe_width_cells;
        let norm = (2.0 * std::f32::consts::PI * w * w).sqrt();
        let b2 = self.gpe_scale_b.map(|b| b * b).unwrap_or(norm);
        let mut out = Vec::with_capacity(n * n);
        for row in 0..n {
            for col in 0..n {
                let dy = (row as f32 + 0.5) * cells - centre;
                let dx = (col as f32 + 0.5) * cells - centre;
                let d2 = dx * dx + dy * dy;
                out.push(b2 / norm * (-d2 / (2.0 * w * w)).exp());
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in ModelKind::ALL {
            assert_eq!(ModelKind::from_name(k.name()).ok(), Some(k));
            let json = serde_json::to_string(&k).ok();
            assert_eq!(json, Some(format!("\"{}\"", k.name())));
        }
        assert!(ModelKind::from_name("sasra2").is_err());
        assert_eq!(Ablation::from_name("no-had").ok(), Some(Ablation::NoHad));
        assert_eq!(Preset::from_name("quick").ok(), Some(Preset::Quick));
    }

    #[test]
    fn presets_validate_and_ablation_needs_sasra() {
        for p in [Preset::Tiny, Preset::Quick, Preset::Paper] {
            for k in ModelKind::ALL {
                assert!(ModelConfig::preset(k, None, p).is_ok());
            }
        }
        let err = ModelConfig::preset(ModelKind::Cma, Some(Ablation::NoSm), Preset::Tiny);
        assert!(matches!(
            err,
            Err(ModelError::Config {
                field: "ablation",
                ..
            })
        ));
        let cfg = ModelConfig {
            heads: 3,
            ..ModelConfig::default()
        };
        assert!(matches!(
            cfg.validate(),
            Err(ModelError::Config { field: "heads", .. })
        ));
        for (kind, ablation) in [
            (ModelKind::Cma, None),
            (ModelKind::Sasra, Some(Ablation::NoSm)),
        ] {
            let cfg = ModelConfig {
                map_position: MapPosition::Directional,
                ..ModelConfig::preset(kind, ablation, Preset::Tiny).unwrap()
            };
            let err = cfg.validate().unwrap_err().to_string();
            assert!(
                err.contains("map_position") && err.contains("reads the map"),
                "{err}"
            );
        }
        assert_eq!(
            MapPosition::from_name("directional").ok(),
            Some(MapPosition::Directional)
        );
        assert!(MapPosition::from_name("left").is_err());
    }

    #[test]
    fn config_json_rejects_unknown_fields() {
        let err = serde_json::from_str::<ModelConfig>(r#"{"hiddn": 3}"#);
        assert!(err.is_err_and(|e| e.to_string().contains("hiddn")));
        let cfg: ModelConfig = serde_json::from_str(r#"{"kind": "cma-sm"}"#).unwrap_or_default();
        assert_eq!(cfg.kind, ModelKind::CmaSm);
        // A config.json written before the direction-aware option reads as the paper's map.
        assert_eq!(cfg.map_position, MapPosition::Gaussian);
        // ... and before the progress monitor, without it.
        assert!(!cfg.progress_monitor);
    }

    #[test]
    fn progress_monitor_is_for_cma_only_and_absent_from_json_when_off() {
        for kind in ModelKind::ALL {
            let cfg = ModelConfig {
                progress_monitor: true,
                ..ModelConfig::preset(kind, None, Preset::Tiny).unwrap()
            };
            let cma = matches!(kind, ModelKind::Cma | ModelKind::CmaSm);
            match cfg.validate() {
                Ok(()) => assert!(cma, "{kind:?} accepted the progress monitor"),
                Err(e) => {
                    let e = e.to_string();
                    assert!(!cma, "{kind:?}: {e}");
                    assert!(
                        e.contains("progress_monitor") && e.contains(kind.name()),
                        "{e}"
                    );
                }
            }
            let json = serde_json::to_string(&cfg).unwrap();
            assert!(json.contains("\"progress_monitor\":true"), "{json}");
            let back: ModelConfig = serde_json::from_str(&json).unwrap();
            assert!(back.progress_monitor);
        }
        let off = ModelConfig::preset(ModelKind::Cma, None, Preset::Tiny).unwrap();
        assert!(!serde_json::to_string(&off).unwrap().contains("progress"));
    }

    #[test]
    fn seq2seq_goes_without_the_previous_action_as_vlnce_does_and_old_files_keep_it() {
        for kind in ModelKind::ALL {
            let cfg = ModelConfig::preset(kind, None, Preset::Tiny).unwrap();
            let seq2seq = matches!(kind, ModelKind::Seq2Seq | ModelKind::Seq2SeqSm);
            assert_eq!(cfg.use_prev_action, !seq2seq, "{kind:?}");
            let json = serde_json::to_string(&cfg).unwrap();
            assert_eq!(json.contains("use_prev_action"), seq2seq, "{json}");
            let back: ModelConfig = serde_json::from_str(&json).unwrap();
            assert_eq!(back, cfg);
            let without = ModelConfig {
                use_prev_action: false,
                ..cfg
            };
            match without.validate() {
                Ok(()) => assert!(seq2seq, "{kind:?} accepted use_prev_action = false"),
                Err(e) => assert!(!seq2seq && e.to_string().contains("use_prev_action"), "{e}"),
            }
        }
        // A Seq2Seq config.json written before the option was trained with the input.
        let old: ModelConfig = serde_json::from_str(r#"{"kind": "seq2seq"}"#).unwrap();
        assert!(old.use_prev_action);
    }

    #[test]
    fn gpe_peaks_at_the_agent() {
        let cfg = ModelConfig::default();
        let f = cfg.gpe_values();
        assert_eq!(f.len(), 400);
        // Tokens (9, 9), (9, 10), (10, 9), (10, 10) surround the centre: d = sqrt(8) cells.
        let expected = (-8.0f32 / 800.0).exp();
        assert!((f[9 * 20 + 9] - expected).abs() < 1e-6);
        assert!(f[0] < f[9 * 20 + 9]);
    }
}
