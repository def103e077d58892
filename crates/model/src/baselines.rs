//! VLN-CE's baselines (SPEC section 8): Seq2Seq and CMA, and their semantic-map variants
//! (Seq2Seq-SM, CMA-SM: the map tokens + GPE through one self-attention block, average
//! pooled, as an extra input). Sizes follow VLN-CE at H = 512 and scale with `hidden`:
//! instruction LSTM H/4 (bidirectional for CMA: H/4 per direction), depth H/4, RGB H/2.

use burn::module::{Module, Param};
use burn::nn::pool::{AdaptiveAvgPool2d, AdaptiveAvgPool2dConfig};
use burn::nn::{
    BiLstm, BiLstmConfig, Embedding, EmbeddingConfig, Gru, GruConfig, Initializer, Linear,
    LinearConfig, Lstm, LstmConfig, Relu,
};
use burn::tensor::activation::softmax;
use burn::tensor::{Bool, Device, Int, Tensor};

use crate::blocks::MASKED_SCORE;
use crate::config::{DEPTH_GRID, PREV_ACTION_VOCAB};
use crate::data::InstructionBatch;
use crate::sasra::MapEncoder;
use crate::ModelConfig;

/// The SM variants' map representation: [`MapEncoder`] (one self-attention layer) averaged
/// over the tokens: `[batch, tokens, map_channels]` -> `[batch, hidden]`.
pub fn pooled_map(map: &MapEncoder, maps: Tensor<3>) -> Tensor<2> {
    map.forward(maps).0.mean_dim(1).squeeze_dim::<2>(1)
}

/// Seq2Seq (VLN-CE): instruction -> word embeddings -> LSTM(H/4) final state; depth features ->
/// linear -> H/4, ReLU; RGB features, global average pool -> linear -> H/2, ReLU;
/// [instruction, depth, rgb (, map) (, embed(a_{t-1}) when `use_prev_action`)] -> GRU(H) ->
/// linear -> 4 logits.
#[derive(Module, Debug)]
pub struct Seq2SeqNet {
    /// Word embeddings `[vocab_size, word_embed_dim]`.
    pub embedding: Embedding,
    /// Instruction LSTM `word_embed_dim -> H/4` (torch gate order i, f, g, o in burn's
    /// `input_gate`, `forget_gate`, `cell_gate`, `output_gate`).
    pub instruction_lstm: Lstm,
    /// Depth `[C_d * 16] -> H/4`.
    pub depth_linear: Linear,
    /// Pooled RGB `C_r -> H/2`.
    pub rgb_linear: Linear,
    /// Previous-action embedding, when the model reads it (`use_prev_action`; VLN-CE's
    /// Seq2Seq does not by default).
    pub prev_action: Option<Embedding>,
    /// The SM variant's map block.
    pub map: Option<MapEncoder>,
    /// The state GRU.
    pub gru: Gru,
    /// Linear `H -> 4`.
    pub head: Linear,
    /// ReLU.
    pub relu: Relu,
}

impl Seq2SeqNet {
    /// Builds the network (`with_map` for Seq2Seq-SM).
    pub fn new(cfg: &ModelConfig, with_map: bool, device: &Device) -> Self {
        let h = cfg.hidden;
        let prev = if cfg.use_prev_action {
            cfg.prev_action_embed_dim
        } else {
            0
        };
        let gru_in = h / 4 + h / 4 + h / 2 + prev + if with_map { h } else { 0 };
        Self {
            embedding: EmbeddingConfig::new(cfg.vocab_size, cfg.word_embed_dim).init(device),
            instruction_lstm: LstmConfig::new(cfg.word_embed_dim, h / 4, true).init(device),
            depth_linear: LinearConfig::new(cfg.depth_channels * DEPTH_GRID * DEPTH_GRID, h / 4)
                .init(device),
            rgb_linear: LinearConfig::new(cfg.rgb_channels, h / 2).init(device),
            prev_action: cfg.use_prev_action.then(|| {
                EmbeddingConfig::new(PREV_ACTION_VOCAB, cfg.prev_action_embed_dim).init(device)
            }),
            map: with_map.then(|| MapEncoder::new(cfg, 1, device)),
            gru: GruConfig::new(gru_in, h, true).init(device),
            head: LinearConfig::new(h, cfg.num_actions).init(device),
            relu: Relu::new(),
        }
    }

    /// The instruction's final LSTM state, `[batch, H/4]`.
    pub fn encode_instruction(&self, ins: &InstructionBatch) -> Tensor<2> {
        let (out, _) = self
            .instruction_lstm
            .forward(self.embedding.forward(ins.tokens.clone()), None);
        (out * ins.last_token.clone().unsqueeze_dim::<3>(2))
            .sum_dim(1)
            .squeeze_dim::<2>(1)
    }

    /// Per-sample visual features: RGB `[n, C_r, 7, 7]`, depth `[n, C_d, 4, 4]`, maps ->
    /// `[n, H/4 + H/2 (+ H)]`.
    pub fn visual(&self, rgb: Tensor<4>, depth: Tensor<4>, maps: Option<Tensor<3>>) -> Tensor<2> {
        let [n, cd, gh, gw] = depth.dims();
        let d = self
            .relu
            .forward(self.depth_linear.forward(depth.reshape([n, cd * gh * gw])));
        let [_, cr, rh, rw] = rgb.dims();
        let r = rgb.reshape([n, cr, rh * rw]).mean_dim(2).reshape([n, cr]);
        let r = self.relu.forward(self.rgb_linear.forward(r));
        let mut parts = vec![d, r];
        if let (Some(map), Some(maps)) = (&self.map, maps) {
            parts.push(pooled_map(map, maps));
        }
        Tensor::cat(parts, 1)
    }

    /// Steps `[batch, steps, ...]` -> logits `[batch, steps, 4]`, from the GRU state `h0`.
    /// Returns the logits and the GRU outputs.
    pub fn decode(
        &self,
        instruction: Tensor<2>,
        visual: Tensor<3>,
        prev: Tensor<2, Int>,
        h0: Option<Tensor<2>>,
    ) -> (Tensor<3>, Tensor<3>) {
        let [b, t, _] = visual.dims();
        let [_, hi] = instruction.dims();
        let ins = instruction.unsqueeze_dim::<3>(1).expand([b, t, hi]);
        let mut parts = vec![ins, visual];
        if let Some(embed) = &self.prev_action {
            parts.push(embed.forward(prev));
        }
        let x = Tensor::cat(parts, 2);
        let h = self.gru.forward(x, h0);
        (self.head.forward(h.clone()), h)
    }
}

/// CMA, built as VLN-CE's `CMANet` (`vlnce_baselines/models/cma_policy.py`) with its sizes
/// scaled by `hidden` (VLN-CE at H = 512: RGB 256 = H/2, depth 128 = H/4, instruction
/// 2 x 128 = H/2, spatial embedding 64 = H/8):
///
/// - the instruction through a bidirectional LSTM (H/4 per direction), padding zeroed;
/// - RGB cells (our 7 x 7 pooled to 4 x 4, as VLN-CE's `SpatialAvgPool`) and depth cells
///   (4 x 4), each with a learned spatial embedding of H/8 channels concatenated
///   (`resnet_encoders.py`, `spatial_output=True`);
/// - GRU1 over [`rgb_linear` (cells averaged -> linear H/2, ReLU), `depth_linear` (flattened
///   -> linear H/4, ReLU), embed(a_{t-1}) (, map)];
/// - text attention: query `state_q(s1)`, keys `text_k(words)`, values the words; visual
///   attention: query `text_q(text)`, keys and values from `rgb_kv` / `depth_kv` (a 1x1
///   conv split into keys of H/2 and values of the branch's size); every attention scaled by
///   `1 / sqrt(H/2)`;
/// - `second_state_compress` ([s1, text, rgb, depth, prev (, map)] -> linear H, ReLU) ->
///   GRU2(H) -> linear -> 4 logits; optionally VLN-CE's progress monitor on GRU2's output.
#[derive(Module, Debug)]
pub struct CmaNet {
    /// Word embeddings.
    pub embedding: Embedding,
    /// Bidirectional instruction LSTM `word_embed_dim -> 2 x H/4`.
    pub instruction_lstm: BiLstm,
    /// RGB pool 7 x 7 -> 4 x 4.
    pub rgb_pool: AdaptiveAvgPool2d,
    /// RGB spatial embedding `[16 cells, H/8]` (VLN-CE's `spatial_embeddings`).
    pub rgb_spatial: Embedding,
    /// Depth spatial embedding `[16 cells, H/8]`.
    pub depth_spatial: Embedding,
    /// RGB cells averaged `C_r + H/8 -> H/2` (ReLU after).
    pub rgb_linear: Linear,
    /// Depth cells flattened `(C_d + H/8) * 16 -> H/4` (ReLU after).
    pub depth_linear: Linear,
    /// RGB keys and values per cell `C_r + H/8 -> H/2 + H/2` (VLN-CE's 1x1 `rgb_kv`).
    pub rgb_kv: Linear,
    /// Depth keys and values per cell `C_d + H/8 -> H/2 + H/4` (`depth_kv`).
    pub depth_kv: Linear,
    /// Previous-action embedding.
    pub prev_action: Embedding,
    /// The SM variant's map block.
    pub map: Option<MapEncoder>,
    /// GRU1 (VLN-CE's `state_encoder`).
    pub gru1: Gru,
    /// Text query from the GRU1 state `H -> H/2`.
    pub state_q: Linear,
    /// Text keys per word `H/2 -> H/2` (VLN-CE's 1x1 `text_k`).
    pub text_k: Linear,
    /// Visual query from the attended text `H/2 -> H/2`.
    pub text_q: Linear,
    /// `second_state_compress`: `[state, text, rgb, depth, prev (, map)] -> H`.
    pub fuse: Linear,
    /// GRU2 (`second_state_encoder`).
    pub gru2: Gru,
    /// Linear `H -> 4`.
    pub head: Linear,
    /// VLN-CE's progress monitor `H -> 1` (tanh after), with `progress_monitor` only.
    pub progress_monitor: Option<Linear>,
    /// ReLU.
    pub relu: Relu,
}

/// The branch sizes of [`CmaNet`] at hidden `h`.
#[derive(Clone, Copy, Debug)]
struct CmaSizes {
    /// Attention keys and queries, H/2.
    key: usize,
    /// RGB output and values, H/2.
    rgb: usize,
    /// Depth output and values, H/4.
    depth: usize,
    /// Spatial embedding channels, H/8 (at least 1).
    spatial: usize,
}

impl CmaSizes {
    fn new(h: usize) -> Self {
        Self {
            key: h / 2,
            rgb: h / 2,
            depth: h / 4,
            spatial: (h / 8).max(1),
        }
    }

    /// Widths of the per-sample visual features, in order: rgb_in, depth_in, rgb keys,
    /// rgb values, depth keys, depth values (all cells).
    fn parts(self) -> [usize; 6] {
        let n = CELLS;
        [
            self.rgb,
            self.depth,
            n * self.key,
            n * self.rgb,
            n * self.key,
            n * self.depth,
        ]
    }
}

/// Cells of each visual grid (4 x 4).
const CELLS: usize = DEPTH_GRID * DEPTH_GRID;

/// VLN-CE's `CMANet._attn` over per-step cells: query `[b, t, c]`, keys `[b, t, cells, c]`,
/// values `[b, t, cells, d]`, scores scaled by `scale` -> `[b, t, d]`.
fn attend_cells(query: Tensor<3>, keys: Tensor<4>, values: Tensor<4>, scale: f32) -> Tensor<3> {
    let scores = (keys * query.unsqueeze_dim::<4>(2))
        .sum_dim(3)
        .mul_scalar(scale);
    let w = softmax(scores, 2);
    (values * w).sum_dim(2).squeeze_dim::<3>(2)
}

impl CmaNet {
    /// Builds the network (`with_map` for CMA-SM).
    pub fn new(cfg: &ModelConfig, with_map: bool, device: &Device) -> Self {
        let h = cfg.hidden;
        let s = CmaSizes::new(h);
        let p = cfg.prev_action_embed_dim;
        let m = if with_map { h } else { 0 };
        let (rgb_c, depth_c) = (cfg.rgb_channels + s.spatial, cfg.depth_channels + s.spatial);
        let words = 2 * (h / 4);
        Self {
            embedding: EmbeddingConfig::new(cfg.vocab_size, cfg.word_embed_dim).init(device),
            instruction_lstm: BiLstmConfig::new(cfg.word_embed_dim, h / 4, true).init(device),
            rgb_pool: AdaptiveAvgPool2dConfig::new([DEPTH_GRID, DEPTH_GRID]).init(),
            rgb_spatial: EmbeddingConfig::new(CELLS, s.spatial).init(device),
            depth_spatial: EmbeddingConfig::new(CELLS, s.spatial).init(device),
            rgb_linear: LinearConfig::new(rgb_c, s.rgb).init(device),
            depth_linear: LinearConfig::new(depth_c * CELLS, s.depth).init(device),
            rgb_kv: LinearConfig::new(rgb_c, s.key + s.rgb).init(device),
            depth_kv: LinearConfig::new(depth_c, s.key + s.depth).init(device),
            prev_action: EmbeddingConfig::new(PREV_ACTION_VOCAB, p).init(device),
            map: with_map.then(|| MapEncoder::new(cfg, 1, device)),
            gru1: GruConfig::new(s.rgb + s.depth + p + m, h, true).init(device),
            state_q: LinearConfig::new(h, s.key).init(device),
            text_k: LinearConfig::new(words, s.key).init(device),
            text_q: LinearConfig::new(words, s.key).init(device),
            fuse: LinearConfig::new(h + words + s.rgb + s.depth + p + m, h).init(device),
            gru2: GruConfig::new(h, h, true).init(device),
            head: LinearConfig::new(h, cfg.num_actions).init(device),
            progress_monitor: cfg.progress_monitor.then(|| progress_monitor(h, device)),
            relu: Relu::new(),
        }
    }

    /// Instruction features `[batch, words, H/2]` (zeros at padding). Each instruction runs
    /// through the bidirectional LSTM at its own length, as packed sequences do, so the reverse
    /// direction never reads padding.
    pub fn encode_instruction(&self, ins: &InstructionBatch) -> Tensor<3> {
        let [b, l] = ins.tokens.dims();
        let parts = (0..b)
            .map(|i| {
                let len = ins.lengths[i].clamp(1, l);
                let tokens = ins.tokens.clone().slice([i..i + 1, 0..len]);
                let out = self
                    .instruction_lstm
                    .forward(self.embedding.forward(tokens), None)
                    .0;
                if len < l {
                    let [_, _, d] = out.dims();
                    Tensor::cat(
                        vec![out, Tensor::zeros([1, l - len, d], &ins.tokens.device())],
                        1,
                    )
                } else {
                    out
                }
            })
            .collect();
        Tensor::cat(parts, 0)
    }

    /// The spatial embedding as VLN-CE lays it beside the features: the `[16, H/8]` table
    /// viewed (not transposed) as `[H/8, 16]` channels x cells, for `n` samples.
    fn spatial(table: &Embedding, n: usize) -> Tensor<3> {
        let w = table.weight.val();
        let [cells, dim] = w.dims();
        w.reshape([1, dim, cells]).expand([n, dim, cells])
    }

    /// Per-sample visual features flattened (everything of a step that does not depend on the
    /// recurrent state): RGB `[n, C_r, 7, 7]`, depth `[n, C_d, 4, 4]`, maps ->
    /// `[n, H/2 + H/4 + 16 (H/2 + H/2 + H/2 + H/4) (+ H)]`: `rgb_linear`, `depth_linear`,
    /// the RGB keys and values and the depth keys and values per cell (cell-major), the pooled
    /// map.
    pub fn visual(&self, rgb: Tensor<4>, depth: Tensor<4>, maps: Option<Tensor<3>>) -> Tensor<2> {
        let s = CmaSizes::new(self.gru2.d_hidden);
        let with_cells = |x: Tensor<4>, table: &Embedding| {
            let [n, c, gh, gw] = x.dims();
            Tensor::cat(vec![x.reshape([n, c, gh * gw]), Self::spatial(table, n)], 1)
        };
        let rgb = with_cells(self.rgb_pool.forward(rgb), &self.rgb_spatial);
        let depth = with_cells(depth, &self.depth_spatial);
        let [n, cr, _] = rgb.dims();
        let [_, cd, _] = depth.dims();
        let rgb_in = self.relu.forward(
            self.rgb_linear
                .forward(rgb.clone().mean_dim(2).reshape([n, cr])),
        );
        let depth_in = self.relu.forward(
            self.depth_linear
                .forward(depth.clone().reshape([n, cd * CELLS])),
        );
        // The 1x1 convolutions: one linear per cell, cells first.
        let rgb_kv = self.rgb_kv.forward(rgb.swap_dims(1, 2));
        let depth_kv = self.depth_kv.forward(depth.swap_dims(1, 2));
        let flat = |x: Tensor<3>| {
            let [n, k, d] = x.dims();
            x.reshape([n, k * d])
        };
        let split = |kv: Tensor<3>, v: usize| {
            let [n, k, _] = kv.dims();
            (
                flat(kv.clone().slice([0..n, 0..k, 0..s.key])),
                flat(kv.slice([0..n, 0..k, s.key..s.key + v])),
            )
        };
        let (rgb_k, rgb_v) = split(rgb_kv, s.rgb);
        let (depth_k, depth_v) = split(depth_kv, s.depth);
        let mut parts = vec![rgb_in, depth_in, rgb_k, rgb_v, depth_k, depth_v];
        if let (Some(map), Some(maps)) = (&self.map, maps) {
            parts.push(pooled_map(map, maps));
        }
        Tensor::cat(parts, 1)
    }

    /// Steps `[batch, steps, ...]` -> logits `[batch, steps, 4]`, from GRU states `h0`; also
    /// returns the final states of GRU1 and GRU2 `[batch, H]` and, with the progress monitor,
    /// its predictions `[batch, steps]` (tanh of a linear of GRU2's output).
    pub fn decode(
        &self,
        words: Tensor<3>,
        words_pad: Tensor<2, Bool>,
        visual: Tensor<3>,
        prev: Tensor<2, Int>,
        h0: Option<(Tensor<2>, Tensor<2>)>,
    ) -> CmaOutput {
        let [b, t, width] = visual.dims();
        let h = self.gru2.d_hidden;
        let s = CmaSizes::new(h);
        let mut at = 0;
        let [rgb_in, depth_in, rgb_k, rgb_v, depth_k, depth_v] = s.parts().map(|w| {
            let part = visual.clone().slice([0..b, 0..t, at..at + w]);
            at += w;
            part
        });
        let map = (width > at).then(|| visual.clone().slice([0..b, 0..t, at..width]));
        let cells = |x: Tensor<3>, d: usize| x.reshape([b, t, CELLS, d]);
        let prev = self.prev_action.forward(prev);
        let mut x1 = vec![rgb_in, depth_in, prev.clone()];
        x1.extend(map.clone());
        let (h1_0, h2_0) = match h0 {
            Some((a, c)) => (Some(a), Some(c)),
            None => (None, None),
        };
        let s1 = self.gru1.forward(Tensor::cat(x1, 2), h1_0);
        let scale = 1.0 / (s.key as f32).sqrt();
        // Text attention: the GRU1 state queries the projected words; values the words.
        let [_, l, _] = words.dims();
        let keys = self.text_k.forward(words.clone());
        let scores = self
            .state_q
            .forward(s1.clone())
            .matmul(keys.swap_dims(1, 2))
            .mask_fill(words_pad.reshape([b, 1, l]).expand([b, t, l]), MASKED_SCORE)
            .mul_scalar(scale);
        let text = softmax(scores, 2).matmul(words);
        let q = self.text_q.forward(text.clone());
        let rgb = attend_cells(q.clone(), cells(rgb_k, s.key), cells(rgb_v, s.rgb), scale);
        let depth = attend_cells(q, cells(depth_k, s.key), cells(depth_v, s.depth), scale);
        let mut x2 = vec![s1.clone(), text, rgb, depth, prev];
        x2.extend(map);
        let fused = self.relu.forward(self.fuse.forward(Tensor::cat(x2, 2)));
        let s2 = self.gru2.forward(fused, h2_0);
        let last = |s: Tensor<3>| s.slice([0..b, t - 1..t, 0..h]).reshape([b, h]);
        CmaOutput {
            logits: self.head.forward(s2.clone()),
            progress: self
                .progress_monitor
                .as_ref()
                .map(|pm| pm.forward(s2.clone()).tanh().reshape([b, t])),
            h1: last(s1),
            h2: last(s2),
        }
    }
}

/// What [`CmaNet::decode`] returns.
#[derive(Clone, Debug)]
pub struct CmaOutput {
    /// `[batch, steps, 4]`.
    pub logits: Tensor<3>,
    /// The progress monitor's predictions `[batch, steps]`, in (-1, 1), with the option on.
    pub progress: Option<Tensor<2>>,
    /// GRU1's state after the last step `[batch, H]`.
    pub h1: Tensor<2>,
    /// GRU2's state after the last step `[batch, H]`.
    pub h2: Tensor<2>,
}

/// VLN-CE's `progress_monitor`: linear `H -> 1`, weights Kaiming-normal for tanh (gain 5/3,
/// fan in), bias 0.
fn progress_monitor(h: usize, device: &Device) -> Linear {
    let mut pm = LinearConfig::new(h, 1)
        .with_initializer(Initializer::KaimingNormal {
            gain: 5.0 / 3.0,
            fan_out_only: false,
        })
        .init(device);
    pm.bias = Some(Param::from_tensor(Tensor::zeros([1], device)));
    pm
}
