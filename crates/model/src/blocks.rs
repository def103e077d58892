//! Blocks shared by SASRA and the baselines: positional encodings, the language encoder
//! transformer, a cross-attention transformer block and incremental attention.
//!
//! Conventions, all PyTorch-equivalent so that a PyTorch twin can reproduce the numbers:
//! - attention is `torch.nn.MultiheadAttention` (scaled dot product, heads split from the
//!   hidden dimension in order); burn keeps separate `query`, `key`, `value`, `output` linears
//!   whose weights are `[d_in, d_out]` (the transpose of torch's `in_proj_weight` blocks and
//!   `out_proj.weight`). Masked scores are set to -1e4 (exp underflows to 0 like torch's -inf).
//! - transformer layers are post-norm (`norm_first = False`), layer-norm eps 1e-5, ReLU in the
//!   feed-forward (torch's `TransformerEncoderLayer` default).

use burn::module::Module;
use burn::nn::activation::ActivationConfig;
use burn::nn::attention::{MultiHeadAttention, MultiHeadAttentionConfig};
use burn::nn::transformer::{
    PositionWiseFeedForward, PositionWiseFeedForwardConfig, TransformerEncoder,
    TransformerEncoderConfig,
};
use burn::nn::{
    Dropout, DropoutConfig, Embedding, EmbeddingConfig, LayerNorm, LayerNormConfig, Linear,
    LinearConfig,
};
use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use crate::data::InstructionBatch;
use crate::dropout::{dropout, feed_forward};
use crate::fused::{attention_inference, softmax_last};
use crate::norm::add_norm;
use crate::ModelConfig;

/// Layer-norm epsilon of every block (torch's default).
pub const LAYER_NORM_EPS: f64 = 1e-5;
/// The score given to masked attention positions.
pub const MASKED_SCORE: f64 = -1.0e4;

/// The fixed sinusoidal positional encoding of Vaswani et al., `[len, dim]`:
/// `PE[p, 2i] = sin(p / 10000^(2i / dim))`, `PE[p, 2i + 1] = cos(p / 10000^(2i / dim))`.
pub fn sinusoidal_values(len: usize, dim: usize) -> Vec<f32> {
    let mut out = vec![0f32; len * dim];
    for p in 0..len {
        for i in 0..dim {
            let exponent = (2 * (i / 2)) as f64 / dim as f64;
            let angle = p as f64 / 10000f64.powf(exponent);
            out[p * dim + i] = if i % 2 == 0 { angle.sin() } else { angle.cos() } as f32;
        }
    }
    out
}

/// [`sinusoidal_values`] for positions `start..start + len` as a tensor `[len, dim]`.
pub fn sinusoidal(start: usize, len: usize, dim: usize, device: &Device) -> Tensor<2> {
    let all = sinusoidal_values(start + len, dim);
    Tensor::from_data(
        TensorData::new(all[start * dim..].to_vec(), [len, dim]),
        device,
    )
}

/// A burn transformer-encoder config with our conventions (post-norm, ReLU, eps 1e-5).
pub fn encoder_config(cfg: &ModelConfig, layers: usize) -> TransformerEncoderConfig {
    TransformerEncoderConfig::new(cfg.hidden, cfg.ff, cfg.heads, layers)
        .with_dropout(cfg.dropout)
        .with_norm_first(false)
        .with_activation(ActivationConfig::Relu)
        .with_layer_norm_eps(LAYER_NORM_EPS)
}

/// Self-attention transformer over `[batch, tokens, hidden]` (the paper's `TRM(x)`, eq. 1):
/// burn's `TransformerEncoder` (post-norm) computed layer by layer with [`attend`], so that its
/// softmax is the fused one. Same weights and the same arithmetic as
/// `TransformerEncoder::forward`, up to rounding.
pub fn self_attend(
    encoder: &TransformerEncoder,
    x: Tensor<3>,
    pad: Option<Tensor<2, Bool>>,
) -> Tensor<3> {
    let mut x = x;
    for layer in &encoder.layers {
        debug_assert!(!layer.norm_first, "our transformers are post-norm");
        let attended = attend(&layer.mha, x.clone(), x.clone(), pad.clone(), None);
        x = add_norm(&layer.norm_1, x, dropout(&layer.dropout, attended));
        let ff = dropout(&layer.dropout, feed_forward(&layer.pwff, x.clone()));
        x = add_norm(&layer.norm_2, x, ff);
    }
    x
}

/// Language encoder transformer (paper section 3.1, "Language Encoder Transformer"):
/// word embeddings `[batch, tokens, word_embed_dim]` -> linear to H -> + fixed sinusoidal PE ->
/// transformer encoder (padding masked) -> `v` `[batch, tokens, hidden]`.
#[derive(Module, Debug)]
pub struct LanguageEncoder {
    /// Word embeddings `[vocab_size, word_embed_dim]` (learned, or a frozen GloVe table).
    pub embedding: Embedding,
    /// Linear `word_embed_dim -> hidden`.
    pub project: Linear,
    /// The transformer (`language_layers` post-norm layers).
    pub encoder: TransformerEncoder,
}

impl LanguageEncoder {
    /// Builds the block.
    pub fn new(cfg: &ModelConfig, device: &Device) -> Self {
        Self {
            embedding: EmbeddingConfig::new(cfg.vocab_size, cfg.word_embed_dim).init(device),
            project: LinearConfig::new(cfg.word_embed_dim, cfg.hidden).init(device),
            encoder: encoder_config(cfg, cfg.language_layers).init(device),
        }
    }

    /// `[batch, tokens]` -> `v` `[batch, tokens, hidden]`.
    pub fn forward(&self, instructions: &InstructionBatch) -> Tensor<3> {
        let x = self
            .project
            .forward(self.embedding.forward(instructions.tokens.clone()));
        let [_, len, hidden] = x.dims();
        let pe = sinusoidal(0, len, hidden, &x.device()).unsqueeze::<3>();
        self_attend(&self.encoder, x + pe, Some(instructions.pad_mask.clone()))
    }
}

/// A cross-attention transformer block, the paper's `TRM(x, v)`: post-norm
/// `y = LN1(x + MHA(x, v, v))`, `out = LN2(y + FF(y))`, keys/values' padding masked.
/// Takes `[batch, queries, hidden]` and `[batch, tokens, hidden]`, returns
/// `[batch, queries, hidden]`.
#[derive(Module, Debug)]
pub struct CrossAttentionLayer {
    /// The attention (queries from `x`, keys and values from the memory).
    pub mha: MultiHeadAttention,
    /// Layer norm after the attention residual.
    pub norm_1: LayerNorm,
    /// Position-wise feed-forward (ReLU).
    pub pwff: PositionWiseFeedForward,
    /// Layer norm after the feed-forward residual.
    pub norm_2: LayerNorm,
    /// Residual dropout.
    pub dropout: Dropout,
}

impl CrossAttentionLayer {
    /// Builds the block.
    pub fn new(cfg: &ModelConfig, device: &Device) -> Self {
        Self {
            mha: mha(cfg, device),
            norm_1: layer_norm(cfg.hidden, device),
            pwff: pwff(cfg, device),
            norm_2: layer_norm(cfg.hidden, device),
            dropout: DropoutConfig::new(cfg.dropout).init(),
        }
    }

    /// `x` `[batch, queries, hidden]` attends to `memory` `[batch, tokens, hidden]`.
    pub fn forward(
        &self,
        x: Tensor<3>,
        memory: Tensor<3>,
        memory_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        self.forward_projected(x, self.project_memory(memory), memory_pad)
    }

    /// The keys and values of `memory` `[batch, tokens, hidden]`: what [`Self::forward`]
    /// computes from it, to be computed once for a memory that many steps attend to.
    pub fn project_memory(&self, memory: Tensor<3>) -> ProjectedMemory {
        ProjectedMemory {
            keys: split_heads(&self.mha, &self.mha.key, memory.clone()),
            values: split_heads(&self.mha, &self.mha.value, memory),
        }
    }

    /// [`Self::forward`] over a memory already projected by [`Self::project_memory`].
    pub fn forward_projected(
        &self,
        x: Tensor<3>,
        memory: ProjectedMemory,
        memory_pad: Tensor<2, Bool>,
    ) -> Tensor<3> {
        let attended = attend_cached(
            &self.mha,
            x.clone(),
            memory.keys,
            memory.values,
            Some(memory_pad),
        );
        let attended = dropout(&self.dropout, attended);
        let y = add_norm(&self.norm_1, x, attended);
        let ff = dropout(&self.dropout, feed_forward(&self.pwff, y.clone()));
        add_norm(&self.norm_2, y, ff)
    }
}

/// A cross-attention's keys and values of its memory, `[batch, heads, tokens, d_k]` each.
#[derive(Clone, Debug)]
pub struct ProjectedMemory {
    /// The keys.
    pub keys: Tensor<4>,
    /// The values.
    pub values: Tensor<4>,
}

impl ProjectedMemory {
    /// The rows `start..start + len` of the batch.
    pub fn narrow(&self, start: usize, len: usize) -> Self {
        Self {
            keys: self.keys.clone().narrow(0, start, len),
            values: self.values.clone().narrow(0, start, len),
        }
    }

    /// The rows `idx` of the batch, in that order.
    pub fn select(&self, idx: &Tensor<1, Int>) -> Self {
        Self {
            keys: self.keys.clone().select(0, idx.clone()),
            values: self.values.clone().select(0, idx.clone()),
        }
    }
}

/// A multi-head attention with the model's sizes.
pub fn mha(cfg: &ModelConfig, device: &Device) -> MultiHeadAttention {
    MultiHeadAttentionConfig::new(cfg.hidden, cfg.heads)
        .with_dropout(cfg.dropout)
        .with_min_float(MASKED_SCORE)
        .init(device)
}

/// A layer norm with eps 1e-5.
pub fn layer_norm(dim: usize, device: &Device) -> LayerNorm {
    LayerNormConfig::new(dim)
        .with_epsilon(LAYER_NORM_EPS)
        .init(device)
}

/// A ReLU position-wise feed-forward `hidden -> ff -> hidden`.
pub fn pwff(cfg: &ModelConfig, device: &Device) -> PositionWiseFeedForward {
    PositionWiseFeedForwardConfig::new(cfg.hidden, cfg.ff)
        .with_dropout(cfg.dropout)
        .with_activation(ActivationConfig::Relu)
        .init(device)
}

/// Projects `[batch, len, hidden]` with `linear` and splits heads: `[batch, heads, len, d_k]`.
pub fn split_heads(mha: &MultiHeadAttention, linear: &Linear, x: Tensor<3>) -> Tensor<4> {
    let [b, len, _] = x.dims();
    linear
        .forward(x)
        .reshape([b, len, mha.n_heads, mha.d_k])
        .swap_dims(1, 2)
}

/// `MultiHeadAttention::forward` of queries `[batch, q, hidden]` over `memory`
/// `[batch, len, hidden]` (keys and values), with an optional key padding mask `[batch, len]`
/// and attention mask `[batch, q, len]` (true = masked): the same weights and arithmetic up to
/// rounding, with the `1/sqrt(d_k)` scale applied to the queries (as torch does) and the fused
/// softmax. Returns `[batch, q, hidden]`.
pub fn attend(
    mha: &MultiHeadAttention,
    query: Tensor<3>,
    memory: Tensor<3>,
    key_pad: Option<Tensor<2, Bool>>,
    attn_mask: Option<Tensor<3, Bool>>,
) -> Tensor<3> {
    let keys = split_heads(mha, &mha.key, memory.clone());
    let values = split_heads(mha, &mha.value, memory);
    attend_projected(mha, query, keys, values, key_pad, attn_mask)
}

/// Attention of new queries `[batch, q, hidden]` over already projected keys and values
/// `[batch, heads, len, d_k]` (a decoding cache), with an optional key padding mask
/// `[batch, len]`; the same arithmetic as [`attend`]. Returns `[batch, q, hidden]`.
pub fn attend_cached(
    mha: &MultiHeadAttention,
    query: Tensor<3>,
    keys: Tensor<4>,
    values: Tensor<4>,
    key_pad: Option<Tensor<2, Bool>>,
) -> Tensor<3> {
    attend_projected(mha, query, keys, values, key_pad, None)
}

fn attend_projected(
    mha: &MultiHeadAttention,
    query: Tensor<3>,
    keys: Tensor<4>,
    values: Tensor<4>,
    key_pad: Option<Tensor<2, Bool>>,
    attn_mask: Option<Tensor<3, Bool>>,
) -> Tensor<3> {
    let [b, q, hidden] = query.dims();
    let query = split_heads(mha, &mha.query, query).mul_scalar(1.0 / (mha.d_k as f32).sqrt());
    if attn_mask.is_none() {
        let fill = mha.min_float as f32;
        if let Some(context) = attention_inference(&query, &keys, &values, key_pad.as_ref(), fill) {
            return mha.output.forward(context);
        }
    }
    let mut scores = query.matmul(keys.transpose());
    if let Some(pad) = key_pad {
        let [_, len] = pad.dims();
        scores = scores.mask_fill(pad.reshape([b, 1, 1, len]), mha.min_float);
    }
    if let Some(mask) = attn_mask {
        let [_, q_len, len] = mask.dims();
        scores = scores.mask_fill(mask.reshape([b, 1, q_len, len]), mha.min_float);
    }
    let weights = dropout(&mha.dropout, softmax_last(scores));
    let context = weights
        .matmul(values)
        .swap_dims(1, 2)
        .reshape([b, q, hidden]);
    mha.output.forward(context)
}

/// `[len, len]` causal mask repeated over the batch, `[batch, len, len]`: true above the
/// diagonal (a step never attends to a later step).
pub fn causal_mask(batch: usize, len: usize, device: &Device) -> Tensor<3, Bool> {
    let mut m = vec![false; len * len];
    for i in 0..len {
        for j in i + 1..len {
            m[i * len + j] = true;
        }
    }
    Tensor::<2, Bool>::from_data(TensorData::new(m, [len, len]), device)
        .unsqueeze::<3>()
        .expand([batch, len, len])
}
