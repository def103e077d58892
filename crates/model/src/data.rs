//! Plain data at the crate's boundary: observations, cached backbone features, episodes.

use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use crate::config::{DEPTH_GRID, PREV_ACTION_VOCAB, RGB_GRID};
use crate::{ModelConfig, ModelError};

/// One agent's observation at one step, as the environment and the semantic map give it.
#[derive(Clone, Copy, Debug)]
pub struct StepObs<'a> {
    /// `rgb_size_px^2 * 3` bytes, HWC RGB8, row 0 at the top.
    pub rgb: &'a [u8],
    /// `depth_size_px^2` values, normalised to 0..1 (10 m = 1), row 0 at the top.
    pub depth: &'a [f32],
    /// `map_tokens * map_channels` values, `[token][channel]`, token = `row * 20 + col`,
    /// row 0 ahead of the agent, col 0 to its left; channels 0..40 the mpcat40 classes
    /// (multi-hot, pooled), channel 40 free space. Ignored by [`crate::Backbones`].
    pub map: &'a [f32],
}

/// The frozen backbones' output for a run of frames, in plain data so that a feature store can
/// cache it (SPEC section 9).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameFeatures {
    /// Number of frames.
    pub frames: usize,
    /// RGB channels `C_r`.
    pub rgb_channels: usize,
    /// Depth channels `C_d`.
    pub depth_channels: usize,
    /// `[frames, C_r, 7, 7]`, row-major.
    pub rgb: Vec<f32>,
    /// `[frames, C_d, 4, 4]`, row-major.
    pub depth: Vec<f32>,
}

impl FrameFeatures {
    /// Values per frame in `rgb`.
    pub fn rgb_len(&self) -> usize {
        self.rgb_channels * RGB_GRID * RGB_GRID
    }

    /// Values per frame in `depth`.
    pub fn depth_len(&self) -> usize {
        self.depth_channels * DEPTH_GRID * DEPTH_GRID
    }

    /// Frame `i` alone.
    pub fn frame(&self, i: usize) -> FrameFeatures {
        let (r, d) = (self.rgb_len(), self.depth_len());
        FrameFeatures {
            frames: 1,
            rgb_channels: self.rgb_channels,
            depth_channels: self.depth_channels,
            rgb: self.rgb[i * r..(i + 1) * r].to_vec(),
            depth: self.depth[i * d..(i + 1) * d].to_vec(),
        }
    }

    /// All frames of `parts`, in order (all must have the same channels).
    pub fn concat(parts: &[FrameFeatures]) -> FrameFeatures {
        let mut out = FrameFeatures {
            rgb_channels: parts.first().map_or(0, |p| p.rgb_channels),
            depth_channels: parts.first().map_or(0, |p| p.depth_channels),
            ..Default::default()
        };
        for p in parts {
            out.frames += p.frames;
            out.rgb.extend_from_slice(&p.rgb);
            out.depth.extend_from_slice(&p.depth);
        }
        out
    }

    /// Checks the sizes against the config.
    pub fn check(&self, cfg: &ModelConfig) -> Result<(), ModelError> {
        if self.rgb_channels != cfg.rgb_channels || self.depth_channels != cfg.depth_channels {
            return Err(ModelError::input(
                "features",
                format!(
                    "channels rgb {} depth {}, the model wants {} and {}",
                    self.rgb_channels, self.depth_channels, cfg.rgb_channels, cfg.depth_channels
                ),
            ));
        }
        if self.rgb.len() != self.frames * self.rgb_len()
            || self.depth.len() != self.frames * self.depth_len()
        {
            return Err(ModelError::input(
                "features",
                format!(
                    "{} frames need {} rgb and {} depth values, got {} and {}",
                    self.frames,
                    self.frames * self.rgb_len(),
                    self.frames * self.depth_len(),
                    self.rgb.len(),
                    self.depth.len()
                ),
            ));
        }
        Ok(())
    }
}

/// One whole episode for training, in plain data (teacher forcing or DAgger: the actions the
/// agent took are `prev_actions`, the labels `expert_actions`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeData {
    /// Instruction tokens (VLN-CE vocabulary; 0 = padding, which is dropped/masked).
    pub instruction: Vec<u32>,
    /// The backbone features of each step, `features.frames == steps`.
    pub features: FrameFeatures,
    /// The map at each step, `[step][token][channel]`.
    pub maps: Vec<f32>,
    /// The previous action at each step: 0 at the start, `1 + a` after action `a`.
    pub prev_actions: Vec<u8>,
    /// The expert's action at each step (the label): 0 STOP, 1 FORWARD, 2 LEFT, 3 RIGHT.
    pub expert_actions: Vec<u8>,
    /// The progress at each step, the target of VLN-CE's progress monitor
    /// (`VLNOracleProgressSensor`): `(d_0 - d_t) / d_0` with `d_t` the geodesic distance from
    /// where the agent is at step t to the goal (`d_0` from the start), 0 where `d_t` is not
    /// finite. Needed only by a model with `progress_monitor`; may be empty otherwise.
    pub progress: Vec<f32>,
}

impl EpisodeData {
    /// Number of steps.
    pub fn steps(&self) -> usize {
        self.expert_actions.len()
    }

    /// Checks every size and value against the config.
    pub fn check(&self, cfg: &ModelConfig) -> Result<(), ModelError> {
        let t = self.steps();
        if t == 0 {
            return Err(ModelError::input(
                "expert_actions",
                "an episode has no steps",
            ));
        }
        if t > cfg.max_steps {
            return Err(ModelError::input(
                "expert_actions",
                format!("{t} steps, more than max_steps = {}", cfg.max_steps),
            ));
        }
        if self.features.frames != t {
            return Err(ModelError::input(
                "features",
                format!("{} frames for {t} steps", self.features.frames),
            ));
        }
        self.features.check(cfg)?;
        if self.prev_actions.len() != t {
            return Err(ModelError::input(
                "prev_actions",
                format!("{} for {t} steps", self.prev_actions.len()),
            ));
        }
        check_prev_actions(&self.prev_actions)?;
        if let Some(a) = self
            .expert_actions
            .iter()
            .find(|&&a| a as usize >= cfg.num_actions)
        {
            return Err(ModelError::input(
                "expert_actions",
                format!("action {a} out of range"),
            ));
        }
        check_maps(cfg, &self.maps, t)?;
        self.check_progress(cfg)?;
        check_instruction(cfg, &self.instruction)
    }

    fn check_progress(&self, cfg: &ModelConfig) -> Result<(), ModelError> {
        let t = self.steps();
        let n = self.progress.len();
        if n == 0 && !cfg.progress_monitor {
            return Ok(());
        }
        if n != t {
            return Err(ModelError::input(
                "progress",
                format!("{n} progress targets for {t} steps (progress_monitor needs one per step)"),
            ));
        }
        match self.progress.iter().find(|p| !p.is_finite()) {
            Some(p) => Err(ModelError::input(
                "progress",
                format!("target {p} is not finite"),
            )),
            None => Ok(()),
        }
    }
}

pub(crate) fn check_prev_actions(prev: &[u8]) -> Result<(), ModelError> {
    match prev.iter().find(|&&a| a as usize >= PREV_ACTION_VOCAB) {
        Some(a) => Err(ModelError::input(
            "prev_actions",
            format!("{a} is not 0 (start) or 1 + action"),
        )),
        None => Ok(()),
    }
}

pub(crate) fn check_maps(cfg: &ModelConfig, maps: &[f32], n: usize) -> Result<(), ModelError> {
    if !cfg.uses_map() && maps.is_empty() {
        return Ok(());
    }
    let want = n * cfg.map_tokens() * cfg.map_channels;
    if maps.len() != want {
        return Err(ModelError::input(
            "maps",
            format!(
                "{} values, expected {want} ({n} x {} tokens x {} channels)",
                maps.len(),
                cfg.map_tokens(),
                cfg.map_channels
            ),
        ));
    }
    Ok(())
}

pub(crate) fn check_instruction(cfg: &ModelConfig, tokens: &[u32]) -> Result<(), ModelError> {
    if tokens.len() > cfg.max_instruction_tokens {
        return Err(ModelError::input(
            "instruction",
            format!(
                "{} tokens, more than max_instruction_tokens = {}",
                tokens.len(),
                cfg.max_instruction_tokens
            ),
        ));
    }
    match tokens.iter().find(|&&t| t as usize >= cfg.vocab_size) {
        Some(t) => Err(ModelError::input(
            "instruction",
            format!("token {t} outside the vocabulary of {}", cfg.vocab_size),
        )),
        None => Ok(()),
    }
}

/// Instructions as tensors: tokens `[batch, tokens]` (trailing padding trimmed to the longest
/// instruction in the batch, at least 1) and the padding mask `[batch, tokens]` (true = padding).
#[derive(Clone, Debug)]
pub struct InstructionBatch {
    /// `[batch, tokens]` token ids.
    pub tokens: Tensor<2, Int>,
    /// `[batch, tokens]`, true where the token is padding (id 0).
    pub pad_mask: Tensor<2, Bool>,
    /// `[batch, tokens]`, one-hot at each instruction's last non-padding token (token 0 for an
    /// empty instruction): selects an LSTM's final state as packed sequences would.
    pub last_token: Tensor<2>,
    /// Tokens of each instruction up to its last non-padding token (at least 1).
    pub lengths: Vec<usize>,
}

impl InstructionBatch {
    /// Builds the batch; tokens are checked against the config.
    pub fn new(
        cfg: &ModelConfig,
        instructions: &[&[u32]],
        device: &Device,
    ) -> Result<Self, ModelError> {
        for ins in instructions {
            check_instruction(cfg, ins)?;
        }
        let len = instructions
            .iter()
            .map(|t| t.iter().rposition(|&x| x != 0).map_or(0, |p| p + 1))
            .max()
            .unwrap_or(0)
            .max(1);
        let b = instructions.len();
        let mut ids = vec![0i64; b * len];
        let mut pad = vec![true; b * len];
        let mut last = vec![0f32; b * len];
        for (i, ins) in instructions.iter().enumerate() {
            let end = ins.iter().rposition(|&x| x != 0).unwrap_or(0);
            last[i * len + end] = 1.0;
            for (j, &t) in ins.iter().take(len).enumerate() {
                ids[i * len + j] = t as i64;
                pad[i * len + j] = t == 0;
            }
        }
        Ok(Self {
            tokens: Tensor::from_data(TensorData::new(ids, [b, len]), device),
            pad_mask: Tensor::from_data(TensorData::new(pad, [b, len]), device),
            last_token: Tensor::from_data(TensorData::new(last, [b, len]), device),
            lengths: instructions
                .iter()
                .map(|t| {
                    t.iter()
                        .rposition(|&x| x != 0)
                        .map_or(1, |p| p + 1)
                        .min(len)
                })
                .collect(),
        })
    }
}

/// A batch of whole episodes of different lengths as tensors, for
/// [`crate::Model::forward_episodes`] and the loss. Padded steps hold zeros and are masked.
#[derive(Clone, Debug)]
pub struct EpisodeBatch {
    /// Number of episodes B.
    pub batch: usize,
    /// Longest episode T.
    pub steps: usize,
    /// Steps of each episode.
    pub lengths: Vec<usize>,
    /// The instructions.
    pub instructions: InstructionBatch,
    /// RGB features of the valid steps, `[valid, C_r, 7, 7]`, episode-major.
    pub rgb: Tensor<4>,
    /// Depth features of the valid steps, `[valid, C_d, 4, 4]`, episode-major.
    pub depth: Tensor<4>,
    /// Maps of the valid steps, `[valid, map_tokens, map_channels]` (absent when the model
    /// reads no map).
    pub maps: Option<Tensor<3>>,
    /// `[B, T]` previous actions (0 in padding).
    pub prev_actions: Tensor<2, Int>,
    /// `[B, T]` expert actions (0 in padding).
    pub expert_actions: Tensor<2, Int>,
    /// `[B, T]` loss weight: `inflection_weight` where the expert action differs from the
    /// previous expert action and at step 0, 1 elsewhere, 0 in padding.
    pub weights: Tensor<2>,
    /// `[B, T]` progress targets (0 in padding), with `progress_monitor` only.
    pub progress: Option<Tensor<2>>,
}

impl EpisodeBatch {
    /// Builds the tensors from plain episodes (each checked against `cfg`).
    pub fn new(
        cfg: &ModelConfig,
        episodes: &[EpisodeData],
        device: &Device,
    ) -> Result<Self, ModelError> {
        if episodes.is_empty() {
            return Err(ModelError::input("episodes", "an empty batch"));
        }
        for e in episodes {
            e.check(cfg)?;
        }
        let b = episodes.len();
        let lengths: Vec<usize> = episodes.iter().map(EpisodeData::steps).collect();
        let t = lengths.iter().copied().max().unwrap_or(1);
        let valid: usize = lengths.iter().sum();
        let instr: Vec<&[u32]> = episodes.iter().map(|e| e.instruction.as_slice()).collect();
        let instructions = InstructionBatch::new(cfg, &instr, device)?;
        let mut rgb = Vec::with_capacity(valid * episodes[0].features.rgb_len());
        let mut depth = Vec::with_capacity(valid * episodes[0].features.depth_len());
        let mut maps = Vec::new();
        let mut prev = vec![0i64; b * t];
        let mut expert = vec![0i64; b * t];
        let mut weights = vec![0f32; b * t];
        let mut progress = vec![0f32; b * t];
        for (i, e) in episodes.iter().enumerate() {
            rgb.extend_from_slice(&e.features.rgb);
            depth.extend_from_slice(&e.features.depth);
            if cfg.uses_map() {
                maps.extend_from_slice(&e.maps);
            }
            for s in 0..e.steps() {
                prev[i * t + s] = e.prev_actions[s] as i64;
                expert[i * t + s] = e.expert_actions[s] as i64;
                let inflection = s == 0 || e.expert_actions[s] != e.expert_actions[s - 1];
                weights[i * t + s] = if inflection {
                    cfg.inflection_weight
                } else {
                    1.0
                };
                if cfg.progress_monitor {
                    progress[i * t + s] = e.progress[s];
                }
            }
        }
        let n_tok = cfg.map_tokens();
        Ok(Self {
            batch: b,
            steps: t,
            lengths,
            instructions,
            rgb: Tensor::from_data(
                TensorData::new(rgb, [valid, cfg.rgb_channels, RGB_GRID, RGB_GRID]),
                device,
            ),
            depth: Tensor::from_data(
                TensorData::new(depth, [valid, cfg.depth_channels, DEPTH_GRID, DEPTH_GRID]),
                device,
            ),
            maps: cfg.uses_map().then(|| {
                Tensor::from_data(
                    TensorData::new(maps, [valid, n_tok, cfg.map_channels]),
                    device,
                )
            }),
            prev_actions: Tensor::from_data(TensorData::new(prev, [b, t]), device),
            expert_actions: Tensor::from_data(TensorData::new(expert, [b, t]), device),
            weights: Tensor::from_data(TensorData::new(weights, [b, t]), device),
            progress: cfg
                .progress_monitor
                .then(|| Tensor::from_data(TensorData::new(progress, [b, t]), device)),
        })
    }
}
