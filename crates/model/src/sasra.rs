//! The SASRA agent (paper section 3; SPEC section 7): [`SlamT`], [`RgbdLinguisticTransformer`],
//! late fusion and the [`HybridActionDecoder`], over the [`LanguageEncoder`]'s `v`.

use burn::module::{Module, Param};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{AdaptiveAvgPool2d, AdaptiveAvgPool2dConfig};
use burn::nn::transformer::{TransformerDecoder, TransformerDecoderConfig, TransformerEncoder};
use burn::nn::{
    Embedding, EmbeddingConfig, Gru, GruConfig, Initializer, Linear, LinearConfig, Relu,
};
use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use crate::blocks::{
    attend, attend_cached, causal_mask, encoder_config, self_attend, sinusoidal, split_heads,
    CrossAttentionLayer, LanguageEncoder, ProjectedMemory, LAYER_NORM_EPS,
};
use crate::config::{Ablation, MapPosition, DEPTH_GRID, PREV_ACTION_VOCAB};
use crate::dropout::{dropout, feed_forward};
use crate::norm::add_norm;
use crate::ModelConfig;

/// Map tokens with the Gaussian positional encoding through self-attention (the first half of
/// SLAM-T, paper eq. 3; also the SM baselines' map block): map `[batch, tokens, map_channels]`
/// -> `linear(map) + GPE` -> `TRM` -> `[batch, tokens, hidden]`.
#[derive(Module, Debug)]
pub struct MapEncoder {
    /// Linear `map_channels -> hidden` over each token's multi-hot classes.
    pub map_embed: Linear,
    /// The GPE's `embed_2D`: linear `1 -> hidden` of the Gaussian `F(d)` of each token.
    pub gpe_embed: Linear,
    /// Self-attention layers over the map tokens.
    pub self_attn: TransformerEncoder,
    /// The direction-aware option's learned 2D encoding (`map_position = directional`): row
    /// part `[tokens per side, hidden]` (token `r * n + c` gets `row[r] + col[c]`), absent under
    /// the paper's Gaussian.
    pub pe_row: Option<Param<Tensor<2>>>,
    /// The learned 2D encoding's column part `[tokens per side, hidden]`.
    pub pe_col: Option<Param<Tensor<2>>>,
    /// `F(d)` per token (fixed, from the config).
    #[module(skip)]
    pub gpe_values: Vec<f32>,
}

impl MapEncoder {
    /// Builds the block with `layers` self-attention layers.
    pub fn new(cfg: &ModelConfig, layers: usize, device: &Device) -> Self {
        let learned = |side: usize| {
            let pe = Initializer::Normal {
                mean: 0.0,
                std: 0.02,
            };
            pe.init([side, cfg.hidden], device)
        };
        let directional = cfg.map_position == MapPosition::Directional;
        Self {
            map_embed: LinearConfig::new(cfg.map_channels, cfg.hidden).init(device),
            gpe_embed: LinearConfig::new(1, cfg.hidden).init(device),
            self_attn: encoder_config(cfg, layers).init(device),
            pe_row: directional.then(|| learned(cfg.map_tokens_per_side)),
            pe_col: directional.then(|| learned(cfg.map_tokens_per_side)),
            gpe_values: cfg.gpe_values(),
        }
    }

    /// The tokens' positional encoding, `[1, tokens, hidden]`: the GPE, plus the learned 2D
    /// encoding under `map_position = directional`.
    pub fn gpe(&self, device: &Device) -> Tensor<3> {
        let n = self.gpe_values.len();
        let f = Tensor::<2>::from_data(TensorData::new(self.gpe_values.clone(), [n, 1]), device);
        let gpe = self.gpe_embed.forward(f).unsqueeze::<3>();
        match (&self.pe_row, &self.pe_col) {
            (Some(row), Some(col)) => {
                let [side, h] = row.dims();
                let pe = row.val().unsqueeze_dim::<3>(1) + col.val().unsqueeze_dim::<3>(0);
                gpe + pe.reshape([1, side * side, h])
            }
            _ => gpe,
        }
    }

    /// `[batch, tokens, map_channels]` -> (`s^s` `[batch, tokens, hidden]`, its positional
    /// encoding `[1, tokens, hidden]`).
    pub fn forward(&self, maps: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
        let gpe = self.gpe(&maps.device());
        let s = self.map_embed.forward(maps) + gpe.clone();
        (self_attend(&self.self_attn, s, None), gpe)
    }
}

/// SLAM-T, the Semantic-Linguistic Attention Map Transformer (paper section 3.1, eqs. 2-4):
/// `s^s = TRM(s + GPE)`, then `ŝ = TRM(s^s + GPE, v)`. Maps `[batch, tokens, map_channels]`
/// and `v` `[batch, words, hidden]` -> `[batch, tokens, hidden]`.
#[derive(Module, Debug)]
pub struct SlamT {
    /// Map embedding + GPE + self-attention.
    pub map: MapEncoder,
    /// Cross-attention: queries `s^s + GPE`, keys/values `v`.
    pub cross_attn: CrossAttentionLayer,
}

impl SlamT {
    /// Builds the block.
    pub fn new(cfg: &ModelConfig, device: &Device) -> Self {
        Self {
            map: MapEncoder::new(cfg, cfg.map_layers, device),
            cross_attn: CrossAttentionLayer::new(cfg, device),
        }
    }

    /// `[batch, tokens, map_channels]`, `v` `[batch, words, hidden]` -> `[batch, tokens, hidden]`.
    pub fn forward(&self, maps: Tensor<3>, v: Tensor<3>, v_pad: Tensor<2, Bool>) -> Tensor<3> {
        self.forward_projected(maps, self.cross_attn.project_memory(v), v_pad)
    }

    /// [`Self::forward`] with `v` already projected by the cross-attention.
    pub fn forward_projected(
        &self,
        maps: Tensor<3>,
        v: ProjectedMemory,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        let (ss, gpe) = self.map.forward(maps);
        self.cross_attn.forward_projected(ss + gpe, v, v_pad)
    }
}

/// The RGBD-Linguistic Cross Attention Transformer (paper section 3.2): early fusion (1x1 conv
/// on the RGB features `[batch, C_r, 7, 7]`, adaptive average pool to 4 x 4, concatenated with
/// the depth features `[batch, C_d, 4, 4]` -> 16 tokens -> linear to H) + learned 2D PE,
/// self-attention, then cross-attention (queries: self-attended tokens + LPE; keys/values `v`).
/// Returns `[batch, 16, hidden]`.
#[derive(Module, Debug)]
pub struct RgbdLinguisticTransformer {
    /// 1x1 conv `C_r -> rgb_reduce_channels`.
    pub rgb_reduce: Conv2d,
    /// Adaptive average pool 7 x 7 -> 4 x 4.
    pub pool: AdaptiveAvgPool2d,
    /// Linear `rgb_reduce_channels + C_d -> hidden` per token.
    pub project: Linear,
    /// Learned 2D PE, row part `[4, hidden]` (token `r * 4 + c` gets `pe_row[r] + pe_col[c]`).
    pub pe_row: Param<Tensor<2>>,
    /// Learned 2D PE, column part `[4, hidden]`.
    pub pe_col: Param<Tensor<2>>,
    /// Self-attention layers over the 16 tokens.
    pub self_attn: TransformerEncoder,
    /// Cross-attention to `v`.
    pub cross_attn: CrossAttentionLayer,
}

impl RgbdLinguisticTransformer {
    /// Builds the block.
    pub fn new(cfg: &ModelConfig, device: &Device) -> Self {
        let pe = Initializer::Normal {
            mean: 0.0,
            std: 0.02,
        };
        Self {
            rgb_reduce: Conv2dConfig::new([cfg.rgb_channels, cfg.rgb_reduce_channels], [1, 1])
                .init(device),
            pool: AdaptiveAvgPool2dConfig::new([DEPTH_GRID, DEPTH_GRID]).init(),
            project: LinearConfig::new(cfg.rgb_reduce_channels + cfg.depth_channels, cfg.hidden)
                .init(device),
            pe_row: pe.init([DEPTH_GRID, cfg.hidden], device),
            pe_col: pe.init([DEPTH_GRID, cfg.hidden], device),
            self_attn: encoder_config(cfg, cfg.rgbd_layers).init(device),
            cross_attn: CrossAttentionLayer::new(cfg, device),
        }
    }

    /// The learned 2D PE, `[1, 16, hidden]`.
    pub fn lpe(&self) -> Tensor<3> {
        let [g, h] = self.pe_row.dims();
        let pe = self.pe_row.val().unsqueeze_dim::<3>(1) + self.pe_col.val().unsqueeze_dim::<3>(0);
        pe.reshape([1, g * g, h])
    }

    /// The fused tokens `i_t` before the PE: `[batch, 16, hidden]`.
    pub fn fuse(&self, rgb: Tensor<4>, depth: Tensor<4>) -> Tensor<3> {
        let r = self.pool.forward(self.rgb_reduce.forward(rgb));
        let x = Tensor::cat(vec![r, depth], 1);
        let [b, c, gh, gw] = x.dims();
        let tokens = x.reshape([b, c, gh * gw]).swap_dims(1, 2);
        self.project.forward(tokens)
    }

    /// RGB `[batch, C_r, 7, 7]`, depth `[batch, C_d, 4, 4]`, `v` -> `î` `[batch, 16, hidden]`.
    pub fn forward(
        &self,
        rgb: Tensor<4>,
        depth: Tensor<4>,
        v: Tensor<3>,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        self.forward_projected(rgb, depth, self.cross_attn.project_memory(v), v_pad)
    }

    /// [`Self::forward`] with `v` already projected by the cross-attention.
    pub fn forward_projected(
        &self,
        rgb: Tensor<4>,
        depth: Tensor<4>,
        v: ProjectedMemory,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        let lpe = self.lpe();
        let is = self_attend(&self.self_attn, self.fuse(rgb, depth) + lpe.clone(), None);
        self.cross_attn.forward_projected(is + lpe, v, v_pad)
    }
}

/// The Hybrid Action Decoder (paper section 3.3): `h_t = GRU([V_e, embed(a_{t-1})])`, then a
/// transformer decoder block over `h_1..h_t` + sinusoidal PE of `t` (causal self-attention along
/// time, cross-attention to `v`), then an MLP (linear, ReLU, linear) to the 4 action logits.
/// With the `no-had` ablation, the logits are `linear(h_t)`.
#[derive(Module, Debug)]
pub struct HybridActionDecoder {
    /// Previous-action embedding `[5, prev_action_embed_dim]` (0 = start, 1 + a).
    pub prev_action: Embedding,
    /// GRU over `[V_e, embed(a_{t-1})]` -> hidden.
    pub gru: Gru,
    /// The temporal cross-modal transformer (absent under `no-had`).
    pub decoder: Option<TransformerDecoder>,
    /// The MLP's first linear `hidden -> hidden` (absent under `no-had`).
    pub mlp_hidden: Option<Linear>,
    /// The output linear `hidden -> num_actions`.
    pub mlp_out: Linear,
    /// ReLU of the MLP.
    pub relu: Relu,
}

/// The decoder's per-episode cache while stepping: per decoder layer, the projected
/// self-attention keys/values of all past steps `[batch, heads, t, d_k]` and the projected
/// cross-attention keys/values of `v` `[batch, heads, words, d_k]`.
#[derive(Clone, Debug, Default)]
pub struct DecoderCache {
    /// Self-attention keys per layer.
    pub self_keys: Vec<Tensor<4>>,
    /// Self-attention values per layer.
    pub self_values: Vec<Tensor<4>>,
    /// Cross-attention keys per layer.
    pub memory_keys: Vec<Tensor<4>>,
    /// Cross-attention values per layer.
    pub memory_values: Vec<Tensor<4>>,
}

impl DecoderCache {
    /// Keeps the rows `idx` (agents) of every cached tensor, in that order.
    pub fn select(&mut self, idx: &Tensor<1, Int>) {
        for tensors in [
            &mut self.self_keys,
            &mut self.self_values,
            &mut self.memory_keys,
            &mut self.memory_values,
        ] {
            for t in tensors.iter_mut() {
                *t = t.clone().select(0, idx.clone());
            }
        }
    }
}

impl HybridActionDecoder {
    /// Builds the block for a `V_e` of `fused` features.
    pub fn new(cfg: &ModelConfig, fused: usize, device: &Device) -> Self {
        let had = cfg.ablation != Some(Ablation::NoHad);
        let decoder =
            TransformerDecoderConfig::new(cfg.hidden, cfg.ff, cfg.heads, cfg.decoder_layers)
                .with_dropout(cfg.dropout)
                .with_norm_first(false)
                .with_activation(burn::nn::activation::ActivationConfig::Relu)
                .with_layer_norm_eps(LAYER_NORM_EPS);
        Self {
            prev_action: EmbeddingConfig::new(PREV_ACTION_VOCAB, cfg.prev_action_embed_dim)
                .init(device),
            gru: GruConfig::new(fused + cfg.prev_action_embed_dim, cfg.hidden, true).init(device),
            decoder: had.then(|| decoder.init(device)),
            mlp_hidden: had.then(|| LinearConfig::new(cfg.hidden, cfg.hidden).init(device)),
            mlp_out: LinearConfig::new(cfg.hidden, cfg.num_actions).init(device),
            relu: Relu::new(),
        }
    }

    /// The GRU's input `[batch, steps, fused + prev_action_embed_dim]`.
    pub fn gru_input(&self, ve: Tensor<3>, prev: Tensor<2, Int>) -> Tensor<3> {
        Tensor::cat(vec![ve, self.prev_action.forward(prev)], 2)
    }

    fn head(&self, x: Tensor<3>) -> Tensor<3> {
        match &self.mlp_hidden {
            Some(l) => self.mlp_out.forward(self.relu.forward(l.forward(x))),
            None => self.mlp_out.forward(x),
        }
    }

    /// Whole episodes: `V_e` `[batch, steps, fused]`, previous actions `[batch, steps]`, `v`
    /// -> logits `[batch, steps, 4]`.
    pub fn forward(
        &self,
        ve: Tensor<3>,
        prev: Tensor<2, Int>,
        v: Tensor<3>,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        let h = self.gru.forward(self.gru_input(ve, prev), None);
        let Some(decoder) = &self.decoder else {
            return self.head(h);
        };
        let [b, t, hidden] = h.dims();
        let mut x = h + sinusoidal(0, t, hidden, &v.device()).unsqueeze::<3>();
        let causal = causal_mask(b, t, &v_pad.device());
        // burn's post-norm `TransformerDecoder::forward`, layer by layer, with the fused
        // attention and the seeded dropout (crate::dropout).
        for layer in &decoder.layers {
            let attended = attend(
                &layer.self_attn,
                x.clone(),
                x.clone(),
                None,
                Some(causal.clone()),
            );
            x = add_norm(&layer.norm_1, x, dropout(&layer.dropout, attended));
            let attended = attend(
                &layer.cross_attn,
                x.clone(),
                v.clone(),
                Some(v_pad.clone()),
                None,
            );
            x = add_norm(&layer.norm_2, x, dropout(&layer.dropout, attended));
            let ff = dropout(&layer.dropout, feed_forward(&layer.pwff, x.clone()));
            x = add_norm(&layer.norm_3, x, ff);
        }
        self.head(x)
    }

    /// Projects `v` for every decoder layer's cross-attention, once per episode.
    pub fn begin(&self, v: &Tensor<3>) -> DecoderCache {
        let mut cache = DecoderCache::default();
        if let Some(decoder) = &self.decoder {
            for layer in &decoder.layers {
                let ca = &layer.cross_attn;
                cache.memory_keys.push(split_heads(ca, &ca.key, v.clone()));
                cache
                    .memory_values
                    .push(split_heads(ca, &ca.value, v.clone()));
            }
        }
        cache
    }

    /// One step: `V_e` `[batch, 1, fused]`, previous action `[batch, 1]`, the GRU state
    /// `[batch, hidden]` (updated), step index `t`, the cache (extended) -> logits `[batch, 4]`.
    pub fn step(
        &self,
        ve: Tensor<3>,
        prev: Tensor<2, Int>,
        hidden: &mut Tensor<2>,
        t: usize,
        cache: &mut DecoderCache,
        v_pad: &Tensor<2, Bool>,
    ) -> Tensor<2> {
        let h = self
            .gru
            .forward(self.gru_input(ve, prev), Some(hidden.clone()));
        let [b, _, dim] = h.dims();
        *hidden = h.clone().reshape([b, dim]);
        let Some(decoder) = &self.decoder else {
            return flatten_step(self.head(h));
        };
        let mut x = h + sinusoidal(t, 1, dim, &v_pad.device()).unsqueeze::<3>();
        for (l, layer) in decoder.layers.iter().enumerate() {
            let sa = &layer.self_attn;
            let k = split_heads(sa, &sa.key, x.clone());
            let v = split_heads(sa, &sa.value, x.clone());
            let (keys, values) = match (cache.self_keys.get(l), cache.self_values.get(l)) {
                (Some(pk), Some(pv)) => (
                    Tensor::cat(vec![pk.clone(), k], 2),
                    Tensor::cat(vec![pv.clone(), v], 2),
                ),
                _ => (k, v),
            };
            let attended = attend_cached(sa, x.clone(), keys.clone(), values.clone(), None);
            if l < cache.self_keys.len() {
                cache.self_keys[l] = keys;
                cache.self_values[l] = values;
            } else {
                cache.self_keys.push(keys);
                cache.self_values.push(values);
            }
            x = add_norm(&layer.norm_1, x, attended);
            let ca = &layer.cross_attn;
            let attended = attend_cached(
                ca,
                x.clone(),
                cache.memory_keys[l].clone(),
                cache.memory_values[l].clone(),
                Some(v_pad.clone()),
            );
            x = add_norm(&layer.norm_2, x, attended);
            x = add_norm(&layer.norm_3, x.clone(), feed_forward(&layer.pwff, x));
        }
        flatten_step(self.head(x))
    }
}

/// The SASRA network: language encoder, SLAM-T (absent under `no-sm`), the RGBD-linguistic
/// transformer, late fusion (mean over each token set, concatenated: `V_e` `[batch, 2H]`, or
/// `[batch, H]` under `no-sm`) and the hybrid action decoder.
#[derive(Module, Debug)]
pub struct SasraNet {
    /// The language encoder transformer (paper section 3.1).
    pub language_encoder: LanguageEncoder,
    /// SLAM-T (paper section 3.1).
    pub slam_t: Option<SlamT>,
    /// The RGBD-linguistic transformer (paper section 3.2).
    pub rgbd: RgbdLinguisticTransformer,
    /// The hybrid action decoder (paper section 3.3).
    pub decoder: HybridActionDecoder,
}

impl SasraNet {
    /// Builds the network.
    pub fn new(cfg: &ModelConfig, device: &Device) -> Self {
        let with_map = cfg.uses_map();
        let fused = if with_map { 2 * cfg.hidden } else { cfg.hidden };
        Self {
            language_encoder: LanguageEncoder::new(cfg, device),
            slam_t: with_map.then(|| SlamT::new(cfg, device)),
            rgbd: RgbdLinguisticTransformer::new(cfg, device),
            decoder: HybridActionDecoder::new(cfg, fused, device),
        }
    }

    /// Late fusion for a set of samples: RGB `[n, C_r, 7, 7]`, depth `[n, C_d, 4, 4]`, maps
    /// `[n, tokens, map_channels]`, and `v` / its padding already selected per sample ->
    /// `V_e` `[n, fused]`.
    pub fn fuse(
        &self,
        rgb: Tensor<4>,
        depth: Tensor<4>,
        maps: Option<Tensor<3>>,
        v: Tensor<3>,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<2> {
        self.fuse_projected(rgb, depth, maps, self.project_memory(v), v_pad)
    }

    /// `v` as the two cross-attentions of a step attend to it (once per episode when
    /// stepping).
    pub fn project_memory(&self, v: Tensor<3>) -> FuseMemory {
        FuseMemory {
            slam_t: self
                .slam_t
                .as_ref()
                .map(|slam_t| slam_t.cross_attn.project_memory(v.clone())),
            rgbd: self.rgbd.cross_attn.project_memory(v),
        }
    }

    /// [`Self::fuse`] with `v` already projected ([`Self::project_memory`]).
    pub fn fuse_projected(
        &self,
        rgb: Tensor<4>,
        depth: Tensor<4>,
        maps: Option<Tensor<3>>,
        v: FuseMemory,
        v_pad: Tensor<2, Bool>,
    ) -> Tensor<2> {
        let i = self
            .rgbd
            .forward_projected(rgb, depth, v.rgbd, v_pad.clone());
        let i = i.mean_dim(1).squeeze_dim::<2>(1);
        match (&self.slam_t, maps, v.slam_t) {
            (Some(slam_t), Some(maps), Some(v)) => {
                let s = slam_t
                    .forward_projected(maps, v, v_pad)
                    .mean_dim(1)
                    .squeeze_dim::<2>(1);
                Tensor::cat(vec![s, i], 1)
            }
            _ => i,
        }
    }
}

/// `v` projected by SASRA's two cross-attentions to it (SLAM-T's, absent under `no-sm`, and
/// the RGBD transformer's).
#[derive(Clone, Debug)]
pub struct FuseMemory {
    /// SLAM-T's keys and values of `v`.
    pub slam_t: Option<ProjectedMemory>,
    /// The RGBD transformer's keys and values of `v`.
    pub rgbd: ProjectedMemory,
}

impl FuseMemory {
    /// The rows `start..start + len` of the batch.
    pub fn narrow(&self, start: usize, len: usize) -> Self {
        Self {
            slam_t: self.slam_t.as_ref().map(|m| m.narrow(start, len)),
            rgbd: self.rgbd.narrow(start, len),
        }
    }

    /// The rows `idx` of the batch, in that order.
    pub fn select(&self, idx: &Tensor<1, Int>) -> Self {
        Self {
            slam_t: self.slam_t.as_ref().map(|m| m.select(idx)),
            rgbd: self.rgbd.select(idx),
        }
    }
}

/// `[batch, 1, n]` -> `[batch, n]`.
pub(crate) fn flatten_step(x: Tensor<3>) -> Tensor<2> {
    let [b, _, n] = x.dims();
    x.reshape([b, n])
}
