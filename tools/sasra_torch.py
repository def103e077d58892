#!/usr/bin/env python3
"""A PyTorch twin of the SASRA model and the Seq2Seq / CMA baselines in crates/model (package
sasra-model).

Development tooling only: the product never runs Python, and no Rust test runs this script (the
tests read the fixtures it writes and that are committed). It needs torch and numpy
(tools/requirements-dev.txt).

The twin rebuilds, with PyTorch's own modules, exactly what crates/model/src builds with burn:

- the language encoder (embedding -> linear to H -> + fixed sinusoidal PE -> post-norm
  nn.TransformerEncoder, ReLU, layer-norm eps 1e-5, padding masked),
- SLAM-T (linear(map) + GPE, GPE = linear(F(d)) of the Gaussian of paper eq. 2; self-attention;
  cross-attention with queries s^s + GPE and keys/values v),
- the RGBD-linguistic transformer (1x1 conv, adaptive average pool 7 -> 4, concatenation with
  the depth features, 16 tokens -> linear, learned 2D PE, self-attention, cross-attention),
- late fusion (token means concatenated, V_e = [mean(SLAM-T), mean(RGBD)]),
- the hybrid action decoder (GRU over [V_e, embed(a_{t-1})], + sinusoidal PE of t, post-norm
  nn.TransformerDecoder with a causal mask and cross-attention to v, MLP linear-ReLU-linear),
- Seq2Seq and CMA as VLN-CE builds them (Seq2SeqNet and CMANet of vlnce_baselines/models/,
  written from VLN-CE's code with its sizes scaled by H; CMA with its progress monitor),
- stepping with a key/value cache, the frozen SmallCnn backbones, the inflection-weighted loss,
  and the training step: Adam (eps 1e-5, burn's default) after clipping each parameter's
  gradient to L2 norm 1 separately (burn's GradientClipping::Norm is per parameter tensor).

Presets (tiny, quick, paper) carry the numbers of crates/model/src/config.rs. Uses:

    python3 tools/sasra_torch.py --preset quick
        One JSON line with the keys of `sasra bench train --preset quick`
        (crates/model/src/bench.rs): 8 episodes x 20 steps, one warm-up then the median of
        three training iterations (backbones without gradients + forward + loss + backward +
        clipped Adam step), and the median batch-1 inference step (backbones + model step).
        Threads: torch.set_num_threads(os.cpu_count()); override with --threads.

    python3 tools/sasra_torch.py --preset quick --profile
        Where an iteration goes (backbones, SLAM-T and RGBD chunks, forward, backward, the
        step), beside the same breakdown from burn:
        cargo test --release -p sasra-model --test parity -- --ignored --nocapture profile_quick

    python3 tools/sasra_torch.py --write-parity crates/model/tests/data/parity
        Writes the fixtures of crates/model/tests/parity.rs at a small config: config.json (as
        Rust's serde reads it), checkpoint.safetensors (the model, with burn-store's tensor
        names and burn's layouts: Linear weights [in, out]), backbones.safetensors, and
        cases.json (inputs and the expected output of every block, of stepping, of the training
        forward, of the loss and of two training steps); and the same for the baselines in
        DIR/seq2seq and DIR/cma (`--kinds seq2seq,cma` writes only those): Seq2Seq and CMA
        rebuilt from VLN-CE's modules (vlnce_baselines/models/seq2seq_policy.py,
        cma_policy.py, encoders/), CMA with its progress monitor.

    python3 tools/sasra_torch.py --params --preset quick --model cma
        The parameter count of a model at a preset.
"""

import argparse
import json
import math
import os
import statistics
import struct
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

RGB_GRID = 7
DEPTH_GRID = 4
PREV_ACTION_VOCAB = 5
BENCH_EPISODES = 8
BENCH_STEPS = 20
LAYER_NORM_EPS = 1e-5
PROGRESS_MONITOR_ALPHA = 1.0  # VLN-CE's MODEL.PROGRESS_MONITOR.alpha


# --------------------------------------------------------------------------------------------
# Config: the same numbers as crates/model/src/config.rs (ModelConfig::preset).
# --------------------------------------------------------------------------------------------

def preset(name):
    base = dict(
        kind="sasra", ablation=None, hidden=512, heads=4, ff=1024, language_layers=2,
        map_layers=1, rgbd_layers=1, decoder_layers=1, dropout=0.1, vocab_size=2504,
        word_embed_dim=50, freeze_word_embeddings=False, max_instruction_tokens=200,
        map_channels=41, map_tokens_per_side=20, map_cells_per_token=4, gpe_width_cells=20.0,
        gpe_scale_b=None, rgb_size_px=224, depth_size_px=256, backbone="small-cnn",
        rgb_channels=256, depth_channels=128, rgb_reduce_channels=128, num_actions=4,
        prev_action_embed_dim=32, inflection_weight=3.2, max_steps=512, branch_chunk=8,
    )
    if name == "paper":
        return base
    if name == "quick":
        return {**base, **dict(hidden=128, ff=256, language_layers=1, dropout=0.0,
                               rgb_size_px=112, depth_size_px=112, rgb_channels=64,
                               depth_channels=32, rgb_reduce_channels=32)}
    if name == "tiny":
        return {**base, **dict(hidden=32, heads=2, ff=64, language_layers=1, dropout=0.0,
                               rgb_size_px=64, depth_size_px=64, rgb_channels=16,
                               depth_channels=8, rgb_reduce_channels=8,
                               prev_action_embed_dim=8)}
    raise SystemExit(f"unknown preset {name!r} (tiny, quick, paper)")


def parity_config():
    """Smaller than tiny, with two layers where layers stack and chunks that straddle episodes."""
    return {**preset("tiny"), **dict(
        hidden=16, heads=2, ff=24, language_layers=2, map_layers=1, rgbd_layers=1,
        decoder_layers=2, vocab_size=40, word_embed_dim=6, max_instruction_tokens=12,
        map_channels=5, map_tokens_per_side=4, map_cells_per_token=2, gpe_width_cells=3.0,
        rgb_size_px=16, depth_size_px=16, rgb_channels=6, depth_channels=4,
        rgb_reduce_channels=3, prev_action_embed_dim=4, max_steps=16, branch_chunk=3)}


def uses_map(cfg):
    return cfg["kind"] == "sasra" and cfg["ablation"] != "no-sm"


# --------------------------------------------------------------------------------------------
# Fixed encodings, computed independently of the Rust code (float64, then float32).
# --------------------------------------------------------------------------------------------

def sinusoidal(start, length, dim):
    """Vaswani et al.: PE[p, 2i] = sin(p / 10000^(2i/d)), PE[p, 2i+1] = cos(p / 10000^(2i/d))."""
    pos = torch.arange(start, start + length, dtype=torch.float64)[:, None]
    div = torch.exp(torch.arange(0, dim, 2, dtype=torch.float64) * (-math.log(10000.0) / dim))
    pe = torch.zeros(length, dim, dtype=torch.float64)
    pe[:, 0::2] = torch.sin(pos * div)
    pe[:, 1::2] = torch.cos(pos * div)[:, : dim // 2]
    return pe.float()


def gpe_values(cfg):
    """Paper eq. 2: F = b^2 / sqrt(2 pi w^2) exp(-d^2 / 2w^2), d in cells from the map centre."""
    n, cells, w = cfg["map_tokens_per_side"], cfg["map_cells_per_token"], cfg["gpe_width_cells"]
    centre = n * cells / 2.0
    c = (np.arange(n) + 0.5) * cells - centre
    d2 = c[:, None] ** 2 + c[None, :] ** 2
    norm = math.sqrt(2 * math.pi * w * w)
    b2 = norm if cfg["gpe_scale_b"] is None else cfg["gpe_scale_b"] ** 2
    return torch.tensor((b2 / norm * np.exp(-d2 / (2 * w * w))).reshape(-1, 1), dtype=torch.float32)


def causal_mask(t):
    return torch.triu(torch.ones(t, t, dtype=torch.bool), diagonal=1)


# --------------------------------------------------------------------------------------------
# The network.
# --------------------------------------------------------------------------------------------

def encoder(cfg, layers):
    layer = nn.TransformerEncoderLayer(
        cfg["hidden"], cfg["heads"], cfg["ff"], dropout=cfg["dropout"], activation="relu",
        layer_norm_eps=LAYER_NORM_EPS, batch_first=True, norm_first=False)
    return nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)


class CrossAttentionLayer(nn.Module):
    """TRM(x, v): y = LN1(x + MHA(x, v, v)), out = LN2(y + FF(y)), v's padding masked."""

    def __init__(self, cfg):
        super().__init__()
        h = cfg["hidden"]
        self.mha = nn.MultiheadAttention(h, cfg["heads"], dropout=cfg["dropout"], batch_first=True)
        self.norm_1 = nn.LayerNorm(h, eps=LAYER_NORM_EPS)
        self.linear_inner = nn.Linear(h, cfg["ff"])
        self.linear_outer = nn.Linear(cfg["ff"], h)
        self.norm_2 = nn.LayerNorm(h, eps=LAYER_NORM_EPS)
        self.dropout = nn.Dropout(cfg["dropout"])

    def forward(self, x, memory, memory_pad):
        a = self.mha(x, memory, memory, key_padding_mask=memory_pad, need_weights=False)[0]
        y = self.norm_1(x + self.dropout(a))
        ff = self.linear_outer(self.dropout(F.relu(self.linear_inner(y))))
        return self.norm_2(y + self.dropout(ff))


class LanguageEncoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.embedding = nn.Embedding(cfg["vocab_size"], cfg["word_embed_dim"])
        self.project = nn.Linear(cfg["word_embed_dim"], cfg["hidden"])
        self.encoder = encoder(cfg, cfg["language_layers"])

    def forward(self, tokens, pad):
        x = self.project(self.embedding(tokens))
        x = x + sinusoidal(0, x.shape[1], x.shape[2])[None]
        return self.encoder(x, src_key_padding_mask=pad)


class SlamT(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.map_embed = nn.Linear(cfg["map_channels"], cfg["hidden"])
        self.gpe_embed = nn.Linear(1, cfg["hidden"])
        self.self_attn = encoder(cfg, cfg["map_layers"])
        self.cross_attn = CrossAttentionLayer(cfg)
        self.register_buffer("gpe_f", gpe_values(cfg), persistent=False)

    def forward(self, maps, v, v_pad):
        gpe = self.gpe_embed(self.gpe_f)[None]
        ss = self.self_attn(self.map_embed(maps) + gpe)
        return self.cross_attn(ss + gpe, v, v_pad)


class Rgbd(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        h = cfg["hidden"]
        self.rgb_reduce = nn.Conv2d(cfg["rgb_channels"], cfg["rgb_reduce_channels"], 1)
        self.project = nn.Linear(cfg["rgb_reduce_channels"] + cfg["depth_channels"], h)
        self.pe_row = nn.Parameter(torch.randn(DEPTH_GRID, h) * 0.02)
        self.pe_col = nn.Parameter(torch.randn(DEPTH_GRID, h) * 0.02)
        self.self_attn = encoder(cfg, cfg["rgbd_layers"])
        self.cross_attn = CrossAttentionLayer(cfg)

    def lpe(self):
        return (self.pe_row[:, None, :] + self.pe_col[None, :, :]).reshape(1, -1, self.pe_row.shape[1])

    def fuse(self, rgb, depth):
        r = F.adaptive_avg_pool2d(self.rgb_reduce(rgb), (DEPTH_GRID, DEPTH_GRID))
        x = torch.cat([r, depth], 1)
        return self.project(x.flatten(2).transpose(1, 2))

    def forward(self, rgb, depth, v, v_pad):
        lpe = self.lpe()
        i_s = self.self_attn(self.fuse(rgb, depth) + lpe)
        return self.cross_attn(i_s + lpe, v, v_pad)


def _heads(x, n):
    b, l, h = x.shape
    return x.reshape(b, l, n, h // n).transpose(1, 2)


def _project(mha, x, which):
    """One of q, k, v of an nn.MultiheadAttention (its packed in_proj), split into heads."""
    w = mha.in_proj_weight.chunk(3)[which]
    b = mha.in_proj_bias.chunk(3)[which]
    return _heads(F.linear(x, w, b), mha.num_heads)


def _attend(mha, query, keys, values, key_pad):
    q = _project(mha, query, 0)
    scores = q @ keys.transpose(-1, -2) / math.sqrt(q.shape[-1])
    if key_pad is not None:
        scores = scores.masked_fill(key_pad[:, None, None, :], float("-inf"))
    ctx = torch.softmax(scores, -1) @ values
    b, n, l, dk = ctx.shape
    return mha.out_proj(ctx.transpose(1, 2).reshape(b, l, n * dk))


class HybridActionDecoder(nn.Module):
    def __init__(self, cfg, fused):
        super().__init__()
        h = cfg["hidden"]
        self.had = cfg["ablation"] != "no-had"
        self.prev_action = nn.Embedding(PREV_ACTION_VOCAB, cfg["prev_action_embed_dim"])
        self.gru = nn.GRU(fused + cfg["prev_action_embed_dim"], h, batch_first=True)
        if self.had:
            layer = nn.TransformerDecoderLayer(
                h, cfg["heads"], cfg["ff"], dropout=cfg["dropout"], activation="relu",
                layer_norm_eps=LAYER_NORM_EPS, batch_first=True, norm_first=False)
            self.decoder = nn.TransformerDecoder(layer, cfg["decoder_layers"])
            self.mlp_hidden = nn.Linear(h, h)
        self.mlp_out = nn.Linear(h, cfg["num_actions"])

    def head(self, x):
        return self.mlp_out(F.relu(self.mlp_hidden(x))) if self.had else self.mlp_out(x)

    def forward(self, ve, prev, v, v_pad):
        h, _ = self.gru(torch.cat([ve, self.prev_action(prev)], 2))
        if not self.had:
            return self.head(h)
        t = h.shape[1]
        x = h + sinusoidal(0, t, h.shape[2])[None]
        out = self.decoder(x, v, tgt_mask=causal_mask(t), memory_key_padding_mask=v_pad)
        return self.head(out)

    def begin(self, v):
        if not self.had:
            return {"mem": []}
        mem = [(_project(l.multihead_attn, v, 1), _project(l.multihead_attn, v, 2))
               for l in self.decoder.layers]
        return {"mem": mem, "self": [None] * len(mem)}

    def step(self, ve, prev, hidden, t, cache, v_pad):
        """ve [B, 1, F], prev [B, 1], hidden [B, H] -> (logits [B, 4], new hidden)."""
        h, _ = self.gru(torch.cat([ve, self.prev_action(prev)], 2), hidden[None].contiguous())
        if not self.had:
            return self.head(h)[:, 0], h[:, 0]
        x = h + sinusoidal(t, 1, h.shape[2])[None]
        for i, layer in enumerate(self.decoder.layers):
            sa = layer.self_attn
            k, v = _project(sa, x, 1), _project(sa, x, 2)
            if cache["self"][i] is not None:
                k = torch.cat([cache["self"][i][0], k], 2)
                v = torch.cat([cache["self"][i][1], v], 2)
            cache["self"][i] = (k, v)
            x = layer.norm1(x + _attend(sa, x, k, v, None))
            mk, mv = cache["mem"][i]
            x = layer.norm2(x + _attend(layer.multihead_attn, x, mk, mv, v_pad))
            x = layer.norm3(x + layer.linear2(F.relu(layer.linear1(x))))
        return self.head(x)[:, 0], h[:, 0]


class Sasra(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        with_map = uses_map(cfg)
        self.language_encoder = LanguageEncoder(cfg)
        self.slam_t = SlamT(cfg) if with_map else None
        self.rgbd = Rgbd(cfg)
        self.decoder = HybridActionDecoder(cfg, 2 * cfg["hidden"] if with_map else cfg["hidden"])

    def fuse(self, rgb, depth, maps, v, v_pad):
        i = self.rgbd(rgb, depth, v, v_pad).mean(1)
        if self.slam_t is None:
            return i
        return torch.cat([self.slam_t(maps, v, v_pad).mean(1), i], 1)

    def forward_episodes(self, batch):
        """Teacher forcing over whole episodes -> logits [B, T, 4] (padded steps included)."""
        v = self.language_encoder(batch["tokens"], batch["pad"])
        episode_of = torch.repeat_interleave(torch.arange(len(batch["lengths"])),
                                             torch.tensor(batch["lengths"]))
        chunk, parts = self.cfg["branch_chunk"], []
        for s in range(0, len(episode_of), chunk):
            idx = episode_of[s:s + chunk]
            maps = None if batch["maps"] is None else batch["maps"][s:s + chunk]
            parts.append(self.fuse(batch["rgb"][s:s + chunk], batch["depth"][s:s + chunk], maps,
                                   v[idx], batch["pad"][idx]))
        flat = torch.cat(parts, 0)
        b, t = len(batch["lengths"]), batch["steps"]
        ve = flat.new_zeros(b, t, flat.shape[1])
        mask = torch.arange(t)[None, :] < torch.tensor(batch["lengths"])[:, None]
        ve = ve.masked_scatter(mask[:, :, None], flat)
        return self.decoder(ve, batch["prev"], v, batch["pad"])

    def begin(self, instructions):
        tokens, pad = instruction_tensors(instructions)
        v = self.language_encoder(tokens, pad)
        return {"v": v, "pad": pad, "t": 0, "cache": self.decoder.begin(v),
                "hidden": torch.zeros(len(instructions), self.cfg["hidden"])}

    def step(self, state, rgb, depth, maps, prev_actions):
        ve = self.fuse(rgb, depth, maps, state["v"], state["pad"])
        prev = torch.tensor(prev_actions, dtype=torch.long)[:, None]
        logits, state["hidden"] = self.decoder.step(ve[:, None], prev, state["hidden"], state["t"],
                                                    state["cache"], state["pad"])
        state["t"] += 1
        return logits


class SmallCnn(nn.Module):
    def __init__(self, c_in, width, c_out, grid):
        super().__init__()
        conv = lambda i, o: nn.Conv2d(i, o, 3, stride=2, padding=1)  # noqa: E731
        self.conv1, self.conv2, self.conv3 = conv(c_in, width), conv(width, 2 * width), conv(2 * width, c_out)
        self.grid = grid

    def forward(self, x):
        for c in (self.conv1, self.conv2, self.conv3):
            x = F.relu(c(x))
        return F.adaptive_avg_pool2d(x, (self.grid, self.grid))


class Backbones(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.small_rgb = SmallCnn(3, 16, cfg["rgb_channels"], RGB_GRID)
        self.small_depth = SmallCnn(1, 8, cfg["depth_channels"], DEPTH_GRID)

    @staticmethod
    def inputs(rgb_u8, depth):
        """rgb [n, S, S, 3] uint8 (HWC), depth [n, S, S] float -> ([n, 3, S, S] in 0..1, [n, 1, S, S])."""
        return torch.as_tensor(rgb_u8).permute(0, 3, 1, 2).float() / 255.0, torch.as_tensor(depth)[:, None]

    def forward(self, rgb, depth):
        """inputs() -> ([n, C_r, 7, 7], [n, C_d, 4, 4])."""
        return self.small_rgb(rgb), self.small_depth(depth)

    @torch.no_grad()
    def encode(self, rgb_u8, depth):
        """rgb [n, S, S, 3] uint8 (HWC), depth [n, S, S] float -> ([n, C_r, 7, 7], [n, C_d, 4, 4])."""
        return self(*self.inputs(rgb_u8, depth))


# --------------------------------------------------------------------------------------------
# Data, loss, training step.
# --------------------------------------------------------------------------------------------

def instruction_tensors(instructions):
    """Trailing padding trimmed to the longest instruction (at least 1 token); 0 = padding."""
    lens = [max((i + 1 for i, t in enumerate(ins) if t != 0), default=0) for ins in instructions]
    n = max(max(lens), 1)
    tokens = torch.zeros(len(instructions), n, dtype=torch.long)
    for b, ins in enumerate(instructions):
        row = list(ins[:n])
        tokens[b, :len(row)] = torch.tensor(row, dtype=torch.long)
    return tokens, tokens == 0


def episode_batch(cfg, episodes):
    """episodes: dicts with instruction, rgb [T, C_r, 7, 7], depth, maps [T, tokens, C], prev, expert."""
    tokens, pad = instruction_tensors([e["instruction"] for e in episodes])
    lengths = [len(e["expert"]) for e in episodes]
    b, t = len(episodes), max(lengths)
    prev = torch.zeros(b, t, dtype=torch.long)
    expert = torch.zeros(b, t, dtype=torch.long)
    weights = torch.zeros(b, t)
    for i, e in enumerate(episodes):
        n = lengths[i]
        prev[i, :n] = torch.as_tensor(e["prev"], dtype=torch.long)
        ex = torch.as_tensor(e["expert"], dtype=torch.long)
        expert[i, :n] = ex
        inflection = torch.ones(n, dtype=torch.bool)
        inflection[1:] = ex[1:] != ex[:-1]
        weights[i, :n] = torch.where(inflection, torch.tensor(cfg["inflection_weight"]), torch.tensor(1.0))
    cat = lambda k: torch.cat([torch.as_tensor(e[k]) for e in episodes], 0)  # noqa: E731
    return dict(tokens=tokens, pad=pad, lengths=lengths, steps=t, rgb=cat("rgb"), depth=cat("depth"),
                maps=cat("maps") if uses_map(cfg) else None, prev=prev, expert=expert, weights=weights)


def inflection_loss(logits, batch):
    """Per episode sum_t(w_t CE_t) / sum_t(w_t), averaged over episodes."""
    logp = torch.log_softmax(logits, 2).gather(2, batch["expert"][:, :, None])[:, :, 0]
    w = batch["weights"]
    return ((-logp * w).sum(1) / w.sum(1)).mean()


F32_MIN_POSITIVE = float(np.finfo(np.float32).tiny)


class Trainer:
    """Adam (burn defaults: betas 0.9 / 0.999, eps 1e-5) after per-parameter clipping to norm 1."""

    def __init__(self, model, lr=2.5e-4, clip=1.0):
        self.model, self.clip = model, clip
        self.optim = torch.optim.Adam(model.parameters(), lr=lr, betas=(0.9, 0.999), eps=1e-5,
                                      foreach=False)

    def train_step(self, batch):
        self.optim.zero_grad(set_to_none=True)
        loss = inflection_loss(self.model.forward_episodes(batch), batch)
        loss.backward()
        if self.clip is not None:
            with torch.no_grad():
                for p in self.model.parameters():
                    if p.grad is not None:
                        coef = self.clip / (p.grad.norm() + F32_MIN_POSITIVE)
                        p.grad.mul_(coef.clamp(max=1.0))
        self.optim.step()
        return loss.item()


def num_params(model):
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


# --------------------------------------------------------------------------------------------
# burn-store names and layouts.
# --------------------------------------------------------------------------------------------

def _linear(out, name, lin):
    out[f"{name}.weight"] = lin.weight.t()
    if lin.bias is not None:
        out[f"{name}.bias"] = lin.bias


def _norm(out, name, ln):
    out[f"{name}.gamma"] = ln.weight
    out[f"{name}.beta"] = ln.bias


def _mha(out, name, mha):
    h = mha.embed_dim
    for i, part in enumerate(("query", "key", "value")):
        out[f"{name}.{part}.weight"] = mha.in_proj_weight[i * h:(i + 1) * h].t()
        out[f"{name}.{part}.bias"] = mha.in_proj_bias[i * h:(i + 1) * h]
    _linear(out, f"{name}.output", mha.out_proj)


def _pwff(out, name, inner, outer):
    _linear(out, f"{name}.linear_inner", inner)
    _linear(out, f"{name}.linear_outer", outer)


def _encoder(out, name, enc):
    for i, l in enumerate(enc.layers):
        p = f"{name}.layers.{i}"
        _mha(out, f"{p}.mha", l.self_attn)
        _pwff(out, f"{p}.pwff", l.linear1, l.linear2)
        _norm(out, f"{p}.norm_1", l.norm1)
        _norm(out, f"{p}.norm_2", l.norm2)


def _cross(out, name, c):
    _mha(out, f"{name}.mha", c.mha)
    _norm(out, f"{name}.norm_1", c.norm_1)
    _pwff(out, f"{name}.pwff", c.linear_inner, c.linear_outer)
    _norm(out, f"{name}.norm_2", c.norm_2)


def _gru(out, name, gru):
    h = gru.hidden_size
    # torch packs the gates r, z, n; burn keeps reset_gate, update_gate, new_gate.
    for i, gate in enumerate(("reset_gate", "update_gate", "new_gate")):
        rows = slice(i * h, (i + 1) * h)
        out[f"{name}.{gate}.input_transform.weight"] = gru.weight_ih_l0[rows].t()
        out[f"{name}.{gate}.input_transform.bias"] = gru.bias_ih_l0[rows]
        out[f"{name}.{gate}.hidden_transform.weight"] = gru.weight_hh_l0[rows].t()
        out[f"{name}.{gate}.hidden_transform.bias"] = gru.bias_hh_l0[rows]


def _conv(out, name, conv):
    out[f"{name}.weight"] = conv.weight
    out[f"{name}.bias"] = conv.bias


def burn_names(model):
    """The model's tensors under burn-store's names (crates/model: `Model.sasra.…`)."""
    out, p = {}, "sasra"
    le = model.language_encoder
    out[f"{p}.language_encoder.embedding.weight"] = le.embedding.weight
    _linear(out, f"{p}.language_encoder.project", le.project)
    _encoder(out, f"{p}.language_encoder.encoder", le.encoder)
    if model.slam_t is not None:
        s = model.slam_t
        _linear(out, f"{p}.slam_t.map.map_embed", s.map_embed)
        _linear(out, f"{p}.slam_t.map.gpe_embed", s.gpe_embed)
        _encoder(out, f"{p}.slam_t.map.self_attn", s.self_attn)
        _cross(out, f"{p}.slam_t.cross_attn", s.cross_attn)
    r = model.rgbd
    _conv(out, f"{p}.rgbd.rgb_reduce", r.rgb_reduce)
    _linear(out, f"{p}.rgbd.project", r.project)
    out[f"{p}.rgbd.pe_row"] = r.pe_row
    out[f"{p}.rgbd.pe_col"] = r.pe_col
    _encoder(out, f"{p}.rgbd.self_attn", r.self_attn)
    _cross(out, f"{p}.rgbd.cross_attn", r.cross_attn)
    d = model.decoder
    out[f"{p}.decoder.prev_action.weight"] = d.prev_action.weight
    _gru(out, f"{p}.decoder.gru", d.gru)
    if d.had:
        for i, l in enumerate(d.decoder.layers):
            q = f"{p}.decoder.decoder.layers.{i}"
            _mha(out, f"{q}.cross_attn", l.multihead_attn)
            _mha(out, f"{q}.self_attn", l.self_attn)
            _pwff(out, f"{q}.pwff", l.linear1, l.linear2)
            _norm(out, f"{q}.norm_1", l.norm1)
            _norm(out, f"{q}.norm_2", l.norm2)
            _norm(out, f"{q}.norm_3", l.norm3)
        _linear(out, f"{p}.decoder.mlp_hidden", d.mlp_hidden)
    _linear(out, f"{p}.decoder.mlp_out", d.mlp_out)
    return out


def backbone_names(bb):
    out = {}
    for name, cnn in (("small_rgb", bb.small_rgb), ("small_depth", bb.small_depth)):
        for c in ("conv1", "conv2", "conv3"):
            _conv(out, f"{name}.{c}", getattr(cnn, c))
    return out


def write_safetensors(path, tensors):
    """A minimal safetensors writer: 8-byte little-endian header length, JSON header, F32 data."""
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        a = np.ascontiguousarray(tensors[name].detach().cpu().numpy().astype("<f4"))
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [offset, offset + a.nbytes]}
        blobs.append(a.tobytes())
        offset += a.nbytes
    raw = json.dumps(header, separators=(",", ":")).encode()
    raw += b" " * (-len(raw) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(raw)))
        f.write(raw)
        for b in blobs:
            f.write(b)


# --------------------------------------------------------------------------------------------
# SplitMix64, vectorised: the same stream as sasra_model::SplitMix64.
# --------------------------------------------------------------------------------------------

class SplitMix64:
    def __init__(self, seed):
        self.state, self.count = np.uint64(seed), 0

    def u64(self, n):
        with np.errstate(over="ignore"):
            k = np.arange(self.count + 1, self.count + n + 1, dtype=np.uint64)
            z = self.state + k * np.uint64(0x9E3779B97F4A7C15)
            z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
            z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        self.count += n
        return z ^ (z >> np.uint64(31))

    def f32(self, n):
        return ((self.u64(n) >> np.uint64(40)).astype(np.float64) / float(1 << 24)).astype(np.float32)


def random_frames(cfg, n, rng):
    s_r, s_d, m = cfg["rgb_size_px"], cfg["depth_size_px"], cfg["map_tokens_per_side"] ** 2 * cfg["map_channels"]
    rgb, depth, maps = [], [], []
    for _ in range(n):
        rgb.append((rng.u64(s_r * s_r * 3) % np.uint64(256)).astype(np.uint8).reshape(s_r, s_r, 3))
        depth.append(rng.f32(s_d * s_d).reshape(s_d, s_d))
        maps.append((rng.f32(m) < 0.1).astype(np.float32).reshape(-1, cfg["map_channels"]))
    return np.stack(rgb), np.stack(depth), np.stack(maps)


# --------------------------------------------------------------------------------------------
# The baselines (crates/model/src/baselines.rs), written after VLN-CE's modules.
# --------------------------------------------------------------------------------------------

CELLS = DEPTH_GRID * DEPTH_GRID


def instruction_lengths(tokens):
    """Tokens up to the last non-padding one, at least 1 (crates/model InstructionBatch)."""
    lens = []
    for row in tokens.tolist():
        nz = [i for i, t in enumerate(row) if t != 0]
        lens.append(max(nz[-1] + 1 if nz else 1, 1))
    return torch.tensor(lens)


class Seq2Seq(nn.Module):
    """VLN-CE's Seq2SeqNet (vlnce_baselines/models/seq2seq_policy.py; `SEQ2SEQ.use_prev_action`
    from the config's `use_prev_action`, which our config.json omits when true, as the parity
    fixture's does; VLN-CE's default and our presets' is false), with VLN-CE's sizes scaled by H: the InstructionEncoder (models/encoders/
    instruction_encoder.py: an LSTM over packed sequences, final state, H/4), the depth encoder's
    `visual_fc` (flatten -> linear H/4 -> ReLU, encoders/resnet_encoders.py
    VlnResnetDepthEncoder), the RGB encoder's `fc` on the globally pooled features (linear H/2
    -> ReLU, TorchVisionResNet; our 7 x 7 features averaged), the state encoder GRU(H) over
    [instruction, depth, rgb, embed(a_{t-1})] and the policy's linear head (ILPolicy's
    CategoricalNet)."""

    def __init__(self, cfg):
        super().__init__()
        h, p = cfg["hidden"], cfg["prev_action_embed_dim"]
        self.embedding = nn.Embedding(cfg["vocab_size"], cfg["word_embed_dim"])
        self.instruction_lstm = nn.LSTM(cfg["word_embed_dim"], h // 4, batch_first=True)
        self.depth_linear = nn.Linear(cfg["depth_channels"] * CELLS, h // 4)
        self.rgb_linear = nn.Linear(cfg["rgb_channels"], h // 2)
        self.use_prev_action = cfg.get("use_prev_action", True)
        if self.use_prev_action:
            self.prev_action = nn.Embedding(PREV_ACTION_VOCAB, p)
        else:
            p = 0
        self.gru = nn.GRU(h // 4 + h // 4 + h // 2 + p, h, batch_first=True)
        self.head = nn.Linear(h, cfg["num_actions"])

    def encode_instruction(self, tokens):
        packed = nn.utils.rnn.pack_padded_sequence(
            self.embedding(tokens), instruction_lengths(tokens), batch_first=True,
            enforce_sorted=False)
        return self.instruction_lstm(packed)[1][0][0]

    def step_once(self, ins, rgb, depth, prev, hidden):
        """One step of N agents -> (logits [N, 4], hidden [1, N, H])."""
        d = F.relu(self.depth_linear(depth.flatten(1)))
        r = F.relu(self.rgb_linear(rgb.flatten(2).mean(2)))
        parts = [ins, d, r] + ([self.prev_action(prev)] if self.use_prev_action else [])
        x = torch.cat(parts, 1)
        out, hidden = self.gru(x[:, None], hidden)
        return self.head(out[:, 0]), hidden

    def begin(self, instructions):
        tokens, _ = instruction_tensors(instructions)
        return {"ins": self.encode_instruction(tokens), "hidden": None}

    def step(self, state, rgb, depth, maps, prev_actions):
        prev = torch.tensor(prev_actions, dtype=torch.long)
        logits, state["hidden"] = self.step_once(state["ins"], rgb, depth, prev, state["hidden"])
        return logits


class Cma(nn.Module):
    """VLN-CE's CMANet (vlnce_baselines/models/cma_policy.py) line by line, its sizes scaled by
    H (RGB 256 = H/2, depth 128 = H/4, the bidirectional InstructionEncoder 2 x H/4, the spatial
    embeddings 64 = H/8, at least 1)."""

    def __init__(self, cfg):
        super().__init__()
        h, p = cfg["hidden"], cfg["prev_action_embed_dim"]
        self.key, self.rgb, self.depth = h // 2, h // 2, h // 4
        sp, words = max(h // 8, 1), 2 * (h // 4)
        rgb_c, depth_c = cfg["rgb_channels"] + sp, cfg["depth_channels"] + sp
        # models/encoders/instruction_encoder.py (bidirectional, final_state_only = False).
        self.embedding = nn.Embedding(cfg["vocab_size"], cfg["word_embed_dim"])
        self.instruction_lstm = nn.LSTM(cfg["word_embed_dim"], h // 4, batch_first=True,
                                        bidirectional=True)
        # models/encoders/resnet_encoders.py, spatial_output=True: `spatial_embeddings`.
        self.rgb_spatial = nn.Embedding(CELLS, sp)
        self.depth_spatial = nn.Embedding(CELLS, sp)
        # cma_policy.py: rgb_linear, depth_linear, rgb_kv, depth_kv, state_q, text_k, text_q,
        # second_state_compress, the two state encoders (GRU), progress_monitor.
        self.rgb_linear = nn.Linear(rgb_c, self.rgb)
        self.depth_linear = nn.Linear(depth_c * CELLS, self.depth)
        self.rgb_kv = nn.Conv1d(rgb_c, self.key + self.rgb, 1)
        self.depth_kv = nn.Conv1d(depth_c, self.key + self.depth, 1)
        self.prev_action = nn.Embedding(PREV_ACTION_VOCAB, p)
        self.gru1 = nn.GRU(self.rgb + self.depth + p, h, batch_first=True)
        self.state_q = nn.Linear(h, self.key)
        self.text_k = nn.Conv1d(words, self.key, 1)
        self.text_q = nn.Linear(words, self.key)
        self.fuse = nn.Linear(h + words + self.rgb + self.depth + p, h)
        self.gru2 = nn.GRU(h, h, batch_first=True)
        self.head = nn.Linear(h, cfg["num_actions"])
        self.progress_monitor = nn.Linear(h, 1) if cfg.get("progress_monitor") else None
        self.scale = 1.0 / (self.key ** 0.5)

    def encode_instruction(self, tokens):
        """[N, 2 x H/4, L] as VLN-CE's InstructionEncoder returns it (zeros past each length)."""
        packed = nn.utils.rnn.pack_padded_sequence(
            self.embedding(tokens), instruction_lengths(tokens), batch_first=True,
            enforce_sorted=False)
        out = nn.utils.rnn.pad_packed_sequence(self.instruction_lstm(packed)[0], batch_first=True,
                                               total_length=tokens.shape[1])[0]
        return out.permute(0, 2, 1)

    @staticmethod
    def with_spatial(x, table):
        """TorchVisionResNet / VlnResnetDepthEncoder.forward with spatial_output: the table
        [16, sp] viewed as [sp, 4, 4] and concatenated to the channels."""
        b, _, hh, ww = x.shape
        spatial = table(torch.arange(0, table.num_embeddings, dtype=torch.long))
        spatial = spatial.view(1, -1, hh, ww).expand(b, table.embedding_dim, hh, ww)
        return torch.cat([x, spatial], 1)

    def _attn(self, q, k, v, mask=None):
        logits = torch.einsum("nc, nci -> ni", q, k)
        if mask is not None:
            logits = logits - mask.float() * 1e8
        attn = F.softmax(logits * self.scale, dim=1)
        return torch.einsum("ni, nci -> nc", attn, v)

    def step_once(self, instruction_embedding, rgb, depth, prev, hidden):
        """CMANet.forward for one step of N agents: rgb [N, C_r, 7, 7], depth [N, C_d, 4, 4],
        prev [N] (0 = start, 1 + a) -> (logits [N, 4], hidden (h1, h2), GRU2's output)."""
        rgb = F.adaptive_avg_pool2d(rgb, (DEPTH_GRID, DEPTH_GRID))  # SpatialAvgPool
        depth_embedding = torch.flatten(self.with_spatial(depth, self.depth_spatial), 2)
        rgb_embedding = torch.flatten(self.with_spatial(rgb, self.rgb_spatial), 2)
        prev_actions = self.prev_action(prev)
        rgb_in = F.relu(self.rgb_linear(rgb_embedding.mean(2)))  # AdaptiveAvgPool1d(1)
        depth_in = F.relu(self.depth_linear(depth_embedding.flatten(1)))
        state_in = torch.cat([rgb_in, depth_in, prev_actions], dim=1)
        h1, h2 = hidden if hidden is not None else (None, None)
        state, h1 = self.gru1(state_in[:, None], h1)
        state = state[:, 0]
        text_state_q = self.state_q(state)
        text_state_k = self.text_k(instruction_embedding)
        text_mask = (instruction_embedding == 0.0).all(dim=1)
        text_embedding = self._attn(text_state_q, text_state_k, instruction_embedding, text_mask)
        rgb_k, rgb_v = torch.split(self.rgb_kv(rgb_embedding), self.key, dim=1)
        depth_k, depth_v = torch.split(self.depth_kv(depth_embedding), self.key, dim=1)
        text_q = self.text_q(text_embedding)
        rgb_embedding = self._attn(text_q, rgb_k, rgb_v)
        depth_embedding = self._attn(text_q, depth_k, depth_v)
        x = torch.cat([state, text_embedding, rgb_embedding, depth_embedding, prev_actions], 1)
        x = F.relu(self.fuse(x))
        x, h2 = self.gru2(x[:, None], h2)
        x = x[:, 0]
        return self.head(x), (h1, h2), x

    def begin(self, instructions):
        tokens, _ = instruction_tensors(instructions)
        return {"words": self.encode_instruction(tokens), "hidden": None}

    def step(self, state, rgb, depth, maps, prev_actions):
        prev = torch.tensor(prev_actions, dtype=torch.long)
        logits, state["hidden"], _ = self.step_once(state["words"], rgb, depth, prev,
                                                    state["hidden"])
        return logits


def baseline_forward(model, batch):
    """Whole episodes through a baseline stepwise -> (logits [B, T, 4], GRU (2) outputs [B, T, H]).
    Padded steps read zero features; their outputs are masked (and compared nowhere)."""
    b, t = len(batch["lengths"]), batch["steps"]
    rgb = batch["rgb"].new_zeros(b, t, *batch["rgb"].shape[1:])
    depth = batch["depth"].new_zeros(b, t, *batch["depth"].shape[1:])
    mask = torch.arange(t)[None, :] < torch.tensor(batch["lengths"])[:, None]
    rgb[mask], depth[mask] = batch["rgb"], batch["depth"]
    memory = model.encode_instruction(batch["tokens"])
    hidden, logits, outs = None, [], []
    for s in range(t):
        if isinstance(model, Cma):
            lg, hidden, out = model.step_once(memory, rgb[:, s], depth[:, s], batch["prev"][:, s],
                                              hidden)
        else:
            lg, hidden = model.step_once(memory, rgb[:, s], depth[:, s], batch["prev"][:, s],
                                         hidden)
            out = hidden[0]
        logits.append(lg)
        outs.append(out)
    return torch.stack(logits, 1), torch.stack(outs, 1)


def progress_loss(model, outs, batch):
    """VLN-CE's progress monitor: tanh(linear(x)), MSE against the progress sensor's value,
    the mean over the batch's valid steps (AuxLosses.reduce), times PROGRESS_MONITOR.alpha."""
    mask = batch["weights"] > 0
    hat = torch.tanh(model.progress_monitor(outs))[:, :, 0]
    loss = F.mse_loss(hat, batch["progress"], reduction="none")
    return PROGRESS_MONITOR_ALPHA * torch.masked_select(loss, mask).mean()


class BaselineLoss(nn.Module):
    """forward_episodes and the loss of VLN-CE's `_update_agent`: the action loss plus the
    progress monitor's, when the model has one."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward_episodes(self, batch):
        return baseline_forward(self.model, batch)[0]

    def loss(self, batch):
        logits, outs = baseline_forward(self.model, batch)
        loss = inflection_loss(logits, batch)
        if getattr(self.model, "progress_monitor", None) is not None:
            loss = loss + progress_loss(self.model, outs, batch)
        return loss


def _lstm(out, name, lstm, suffix=""):
    h = lstm.hidden_size
    # torch packs the gates i, f, g, o.
    for i, gate in enumerate(("input_gate", "forget_gate", "cell_gate", "output_gate")):
        rows = slice(i * h, (i + 1) * h)
        out[f"{name}.{gate}.input_transform.weight"] = getattr(lstm, f"weight_ih_l0{suffix}")[rows].t()
        out[f"{name}.{gate}.input_transform.bias"] = getattr(lstm, f"bias_ih_l0{suffix}")[rows]
        out[f"{name}.{gate}.hidden_transform.weight"] = getattr(lstm, f"weight_hh_l0{suffix}")[rows].t()
        out[f"{name}.{gate}.hidden_transform.bias"] = getattr(lstm, f"bias_hh_l0{suffix}")[rows]


def _conv1x1(out, name, conv):
    """A 1x1 Conv1d as the burn Linear that computes it: weight [in, out]."""
    out[f"{name}.weight"] = conv.weight[:, :, 0].t()
    out[f"{name}.bias"] = conv.bias


def baseline_burn_names(model):
    out = {}
    if isinstance(model, Seq2Seq):
        p = "seq2seq"
        out[f"{p}.embedding.weight"] = model.embedding.weight
        _lstm(out, f"{p}.instruction_lstm", model.instruction_lstm)
        _linear(out, f"{p}.depth_linear", model.depth_linear)
        _linear(out, f"{p}.rgb_linear", model.rgb_linear)
        if model.use_prev_action:
            out[f"{p}.prev_action.weight"] = model.prev_action.weight
        _gru(out, f"{p}.gru", model.gru)
        _linear(out, f"{p}.head", model.head)
        return out
    p = "cma"
    out[f"{p}.embedding.weight"] = model.embedding.weight
    _lstm(out, f"{p}.instruction_lstm.forward", model.instruction_lstm)
    _lstm(out, f"{p}.instruction_lstm.reverse", model.instruction_lstm, "_reverse")
    out[f"{p}.rgb_spatial.weight"] = model.rgb_spatial.weight
    out[f"{p}.depth_spatial.weight"] = model.depth_spatial.weight
    for name in ("rgb_linear", "depth_linear", "state_q", "text_q", "fuse", "head"):
        _linear(out, f"{p}.{name}", getattr(model, name))
    for name in ("rgb_kv", "depth_kv", "text_k"):
        _conv1x1(out, f"{p}.{name}", getattr(model, name))
    out[f"{p}.prev_action.weight"] = model.prev_action.weight
    _gru(out, f"{p}.gru1", model.gru1)
    _gru(out, f"{p}.gru2", model.gru2)
    if model.progress_monitor is not None:
        _linear(out, f"{p}.progress_monitor", model.progress_monitor)
    return out


def baseline_parity_config(kind):
    cfg = {**parity_config(), "kind": kind}
    if kind == "cma":
        cfg["progress_monitor"] = True
    return cfg


class BaselineTrainer(Trainer):
    def train_step(self, batch):
        self.optim.zero_grad(set_to_none=True)
        loss = self.model.loss(batch)
        loss.backward()
        with torch.no_grad():
            for p in self.model.parameters():
                if p.grad is not None:
                    coef = self.clip / (p.grad.norm() + F32_MIN_POSITIVE)
                    p.grad.mul_(coef.clamp(max=1.0))
        self.optim.step()
        return loss.item()


def parity_episodes(cfg, gen, extra):
    """The parity fixtures' two episodes: instruction, expert and previous actions, random RGB
    and depth features from `gen`, then `extra(t)`'s entries (drawn after them, in that order,
    so every fixture draws its inputs as it always has)."""
    episodes = []
    for ins, ex in zip([[5, 9, 33, 7, 12, 3, 21], [14, 2, 39, 8, 0, 0]],
                       [[1, 1, 2, 1, 3], [2, 0, 0]]):
        t = len(ex)
        e = dict(
            instruction=ins, expert=ex, prev=[0] + [a + 1 for a in ex[:-1]],
            rgb=torch.randn(t, cfg["rgb_channels"], RGB_GRID, RGB_GRID, generator=gen),
            depth=torch.rand(t, cfg["depth_channels"], DEPTH_GRID, DEPTH_GRID, generator=gen))
        e.update(extra(t))
        episodes.append(e)
    return episodes


def write_baseline_parity(outdir, kind):
    """tests/data/parity/<kind>/: config.json, checkpoint.safetensors and cases.json (inputs,
    the logits of the valid steps, stepping, the loss and two clipped Adam steps)."""
    cfg = baseline_parity_config(kind)
    torch.manual_seed(10)
    gen = torch.Generator().manual_seed(11)
    model = Seq2Seq(cfg) if kind == "seq2seq" else Cma(cfg)
    _randomise(model, gen)
    wrapped = BaselineLoss(model)
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, "config.json"), "w") as f:
        json.dump(cfg, f, indent=2)
        f.write("\n")
    write_safetensors(os.path.join(outdir, "checkpoint.safetensors"), baseline_burn_names(model))
    episodes = parity_episodes(cfg, gen, lambda t: dict(
        maps=torch.zeros(t, 0), progress=torch.rand(t, generator=gen) * 1.5 - 0.5))
    instructions = [e["instruction"] for e in episodes]
    experts = [e["expert"] for e in episodes]
    batch = episode_batch(cfg, episodes)
    lengths, t = batch["lengths"], batch["steps"]
    batch["progress"] = torch.zeros(len(episodes), t)
    for i, e in enumerate(episodes):
        batch["progress"][i, :lengths[i]] = e["progress"]
    valid = torch.arange(t)[None, :] < torch.tensor(lengths)[:, None]
    cases = {"generator": f"tools/sasra_torch.py --write-parity (kind {kind})",
             "torch": torch.__version__}
    cases["episodes"] = [dict(instruction=e["instruction"], expert_actions=e["expert"],
                              prev_actions=e["prev"], rgb=_list(e["rgb"]), depth=_list(e["depth"]),
                              progress=_list(e["progress"])) for e in episodes]
    with torch.no_grad():
        logits = wrapped.forward_episodes(batch)
        cases["valid_logits"] = _list(logits[valid])
        cases["action_loss"] = inflection_loss(logits, batch).item()
        cases["loss"] = wrapped.loss(batch).item()
        state = model.begin(instructions)
        stepped = []
        for s in range(len(experts[1])):
            idx = [s, len(experts[0]) + s]
            stepped.append(_list(model.step(state, batch["rgb"][idx], batch["depth"][idx], None,
                                            [e["prev"][s] for e in episodes])))
        cases["stepped_pair"] = stepped
        pair = torch.tensor(stepped).reshape(len(stepped), 2, 4)
        assert torch.allclose(pair[:, 0], logits[0, :len(stepped)], atol=1e-6)
        assert torch.allclose(pair[:, 1], logits[1, :len(stepped)], atol=1e-6)
    trainer = BaselineTrainer(wrapped, lr=1e-2, clip=1.0)
    cases["train_lr"] = 1e-2
    cases["train_losses"] = [trainer.train_step(batch) for _ in range(2)]
    with torch.no_grad():
        logits = wrapped.forward_episodes(batch)
        cases["trained_valid_logits"] = _list(logits[valid])
        cases["trained_loss"] = wrapped.loss(batch).item()
    cases["params"] = num_params(model)
    with open(os.path.join(outdir, "cases.json"), "w") as f:
        json.dump(cases, f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {outdir}: {num_params(model)} parameters", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# The benchmark (crates/model/src/bench.rs, measured the same way).
# --------------------------------------------------------------------------------------------

def median(xs):
    """bench.rs median: the element at len / 2 of the sorted values."""
    return sorted(xs)[len(xs) // 2]


def bench(preset_name, threads):
    torch.set_num_threads(threads)
    cfg = preset(preset_name)
    torch.manual_seed(1)
    backbones = Backbones(cfg).eval()
    torch.manual_seed(2)
    model = Sasra(cfg).train()
    trainer = Trainer(model)
    rng = SplitMix64(3)
    rgb, depth, maps = random_frames(cfg, BENCH_EPISODES * BENCH_STEPS, rng)
    inputs = []
    for _ in range(BENCH_EPISODES):
        ins = (2 + rng.u64(60) % np.uint64(cfg["vocab_size"] - 2)).astype(np.int64).tolist()
        expert = (rng.u64(BENCH_STEPS) % np.uint64(4)).astype(np.int64).tolist()
        inputs.append((ins, [0] + [a + 1 for a in expert[:-1]], expert))

    def iteration():
        start = time.perf_counter()
        episodes = []
        for e, (ins, prev, expert) in enumerate(inputs):
            sl = slice(e * BENCH_STEPS, (e + 1) * BENCH_STEPS)
            fr, fd = backbones.encode(rgb[sl], depth[sl])
            episodes.append(dict(instruction=ins, rgb=fr, depth=fd, maps=torch.from_numpy(maps[sl]),
                                 prev=prev, expert=expert))
        trainer.train_step(episode_batch(cfg, episodes))
        return time.perf_counter() - start

    iteration()
    times = [iteration() for _ in range(3)]
    model.eval()
    step_times = []
    with torch.no_grad():
        state = model.begin([inputs[0][0]])
        for s in range(BENCH_STEPS):
            start = time.perf_counter()
            fr, fd = backbones.encode(rgb[s:s + 1], depth[s:s + 1])
            model.step(state, fr, fd, torch.from_numpy(maps[s:s + 1]), [inputs[0][1][s]])
            if s > 0:
                step_times.append((time.perf_counter() - start) * 1e3)
    return dict(kind="sasra", preset=preset_name, iteration_s=median(times), step_ms=median(step_times),
                params=num_params(model), episodes=BENCH_EPISODES, steps=BENCH_STEPS,
                map_tokens=cfg["map_tokens_per_side"] ** 2, framework=f"pytorch {torch.__version__}",
                threads=threads)


BENCH_ENCODE_FRAMES = 160  # bench.rs BENCH_ENCODE_FRAMES
BENCH_PRETRAIN_BATCH = 32  # bench.rs BENCH_PRETRAIN_BATCH
PATCH_CLASSES, ROOM_TYPES, LAYOUT_CELLS, RAYS = 40, 8, 64, 5  # pretrain.rs


class PretrainNet(nn.Module):
    """crates/model/src/pretrain.rs PretrainNet: the backbones with the four pretraining heads."""

    def __init__(self, cfg):
        super().__init__()
        self.backbones = Backbones(cfg)
        cd = cfg["depth_channels"] * DEPTH_GRID * DEPTH_GRID
        self.patch_head = nn.Conv2d(cfg["rgb_channels"], PATCH_CLASSES, 1)
        self.room_head = nn.Linear(cfg["rgb_channels"], ROOM_TYPES)
        self.layout_head = nn.Linear(cd, LAYOUT_CELLS)
        self.ray_head = nn.Linear(cd, RAYS)

    def step_loss(self, rgb_u8, depth, patch_t, room, layout_t, rays_t):
        """pretrain.rs PretrainTrainer::step's total loss, from the frames' bytes."""
        fr, fd = self.backbones(*self.backbones.inputs(rgb_u8, depth))
        n = fr.shape[0]
        patch = self.patch_head(fr).reshape(n, -1)
        room_logits = self.room_head(fr.mean(dim=(2, 3)))
        flat = fd.reshape(n, -1)
        bce = F.binary_cross_entropy_with_logits
        return (bce(patch, patch_t) + F.cross_entropy(room_logits, room)
                + bce(self.layout_head(flat), layout_t)
                + F.mse_loss(torch.sigmoid(self.ray_head(flat)), rays_t))


def bench_encoders(preset_name, threads, repeats=5):
    """bench.rs bench_encoders, with the same JSON keys."""
    torch.set_num_threads(threads)
    cfg = preset(preset_name)
    torch.manual_seed(1)
    backbones = Backbones(cfg).eval()
    rng = SplitMix64(5)
    rgb, depth, _ = random_frames(cfg, BENCH_ENCODE_FRAMES, rng)
    with torch.no_grad():
        inputs = Backbones.inputs(rgb, depth)

        def encode():
            start = time.perf_counter()
            backbones(*inputs)
            return time.perf_counter() - start
        encode()
        encode_s = median([encode() for _ in range(repeats)])
    net = PretrainNet(cfg).train()
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    b = BENCH_PRETRAIN_BATCH
    gen = torch.Generator().manual_seed(6)
    patch_t = (torch.rand(b, PATCH_CLASSES * RGB_GRID * RGB_GRID, generator=gen) < 0.1).float()
    room = torch.arange(b) % ROOM_TYPES
    layout_t = (torch.rand(b, LAYOUT_CELLS, generator=gen) < 0.5).float()
    rays_t = torch.rand(b, RAYS, generator=gen)

    def step():
        start = time.perf_counter()
        opt.zero_grad()
        net.step_loss(rgb[:b], depth[:b], patch_t, room, layout_t, rays_t).backward()
        opt.step()
        return time.perf_counter() - start
    step()
    pretrain_step_s = median([step() for _ in range(repeats)])
    return dict(bench="encoders", preset=preset_name, frames=BENCH_ENCODE_FRAMES, encode_s=encode_s,
                pretrain_batch=b, pretrain_step_s=pretrain_step_s,
                framework=f"pytorch {torch.__version__}", threads=threads)


def profile(preset_name, threads):
    """The breakdown that crates/model/tests/parity.rs `profile_quick` prints for burn."""
    torch.set_num_threads(threads)
    cfg = preset(preset_name)
    torch.manual_seed(1)
    backbones = Backbones(cfg).eval()
    rgb, depth, maps = random_frames(cfg, BENCH_EPISODES * BENCH_STEPS, SplitMix64(3))
    ms = lambda start: (time.perf_counter() - start) * 1e3  # noqa: E731
    start = time.perf_counter()
    episodes = []
    for e in range(BENCH_EPISODES):
        sl = slice(e * BENCH_STEPS, (e + 1) * BENCH_STEPS)
        fr, fd = backbones.encode(rgb[sl], depth[sl])
        expert = [s % 4 for s in range(BENCH_STEPS)]
        episodes.append(dict(instruction=list(range(2, 62)), rgb=fr, depth=fd, maps=torch.from_numpy(maps[sl]),
                             prev=[0] + [a + 1 for a in expert[:-1]], expert=expert))
    print(f"backbones, 8 x 20 frames: {ms(start):.0f} ms")
    torch.manual_seed(2)
    model = Sasra(cfg)
    batch = episode_batch(cfg, episodes)
    n = cfg["branch_chunk"]
    with torch.no_grad():
        v = model.language_encoder(batch["tokens"], batch["pad"])
        v8, pad8 = v[[0] * n], batch["pad"][[0] * n]
        for _ in range(2):
            start = time.perf_counter()
            model.slam_t(batch["maps"][:n], v8, pad8)
            slam = ms(start)
            start = time.perf_counter()
            model.rgbd(batch["rgb"][:n], batch["depth"][:n], v8, pad8)
            rgbd = ms(start)
            start = time.perf_counter()
            model.forward_episodes(batch)
            print(f"inference: SLAM-T chunk of 8 {slam:.1f} ms, RGBD chunk {rgbd:.1f} ms, "
                  f"forward_episodes {ms(start):.0f} ms")
    for _ in range(2):
        start = time.perf_counter()
        loss = inflection_loss(model.forward_episodes(batch), batch)
        forward = ms(start)
        start = time.perf_counter()
        loss.backward()
        print(f"autodiff: forward + loss {forward:.0f} ms, backward {ms(start):.0f} ms")
    trainer = Trainer(model)
    for _ in range(2):
        start = time.perf_counter()
        trainer.train_step(batch)
        print(f"train_step (forward + backward + clipped Adam): {ms(start):.0f} ms")


# --------------------------------------------------------------------------------------------
# Parity fixtures.
# --------------------------------------------------------------------------------------------

def _randomise(module, gen):
    """Non-trivial biases, layer norms and PEs, so that a swapped or transposed tensor shows."""
    with torch.no_grad():
        for name, p in module.named_parameters():
            leaf = name.rsplit(".", 1)[-1]
            if "norm" in name and leaf == "weight":
                p.copy_(1.0 + 0.2 * torch.randn(p.shape, generator=gen))
            elif leaf.endswith("bias") or "norm" in name:
                p.copy_(0.2 * torch.randn(p.shape, generator=gen))
            elif leaf in ("pe_row", "pe_col"):
                p.copy_(0.5 * torch.randn(p.shape, generator=gen))


def _list(t):
    return [float(x) for x in np.asarray(t.detach(), dtype=np.float32).reshape(-1)]


def write_parity(outdir):
    cfg = parity_config()
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(1)
    model = Sasra(cfg)
    _randomise(model, gen)
    backbones = Backbones(cfg)
    _randomise(backbones, gen)
    model.eval()
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, "config.json"), "w") as f:
        json.dump(cfg, f, indent=2)
        f.write("\n")
    write_safetensors(os.path.join(outdir, "checkpoint.safetensors"), burn_names(model))
    write_safetensors(os.path.join(outdir, "backbones.safetensors"), backbone_names(backbones))

    n_tok, c_map = cfg["map_tokens_per_side"] ** 2, cfg["map_channels"]
    episodes = parity_episodes(cfg, gen, lambda t: dict(
        maps=(torch.rand(t, n_tok, c_map, generator=gen) < 0.3).float()))
    instructions = [e["instruction"] for e in episodes]
    experts = [e["expert"] for e in episodes]
    batch = episode_batch(cfg, episodes)
    cases = {"generator": "tools/sasra_torch.py --write-parity", "torch": torch.__version__}
    cases["episodes"] = [dict(instruction=e["instruction"], expert_actions=e["expert"],
                              prev_actions=e["prev"], rgb=_list(e["rgb"]), depth=_list(e["depth"]),
                              maps=_list(e["maps"])) for e in episodes]
    with torch.no_grad():
        cases["sinusoidal_5x16"] = _list(sinusoidal(0, 5, cfg["hidden"]))
        cases["gpe_values"] = _list(gpe_values(cfg))
        # Blocks, over the first step of each episode (sample i reads instruction i).
        v = model.language_encoder(batch["tokens"], batch["pad"])
        cases["v"] = _list(v)
        first = [0, len(experts[0])]
        rgb, depth, maps = batch["rgb"][first], batch["depth"][first], batch["maps"][first]
        cases["slam_t"] = _list(model.slam_t(maps, v, batch["pad"]))
        cases["rgbd_fuse"] = _list(model.rgbd.fuse(rgb, depth))
        cases["rgbd"] = _list(model.rgbd(rgb, depth, v, batch["pad"]))
        cases["ve"] = _list(model.fuse(rgb, depth, maps, v, batch["pad"]))
        # Stepping both agents together for the shorter episode's steps.
        state = model.begin(instructions)
        stepped = []
        for t in range(len(experts[1])):
            idx = [t, len(experts[0]) + t]
            stepped.append(_list(model.step(state, batch["rgb"][idx], batch["depth"][idx], batch["maps"][idx],
                                            [e["prev"][t] for e in episodes])))
        # Episode 0 alone for all its steps.
        state = model.begin(instructions[:1])
        alone = [_list(model.step(state, batch["rgb"][t:t + 1], batch["depth"][t:t + 1],
                                  batch["maps"][t:t + 1], [episodes[0]["prev"][t]]))
                 for t in range(len(experts[0]))]
        logits = model.forward_episodes(batch)
        cases["stepped_pair"] = stepped
        cases["stepped_alone"] = alone
        cases["logits"] = _list(logits)
        cases["loss"] = inflection_loss(logits, batch).item()
        # Self-check: stepping equals the training forward in the twin too.
        pair = torch.tensor(stepped).reshape(len(stepped), 2, 4)
        assert torch.allclose(pair[:, 0], logits[0, :len(stepped)], atol=1e-5)
        assert torch.allclose(pair[:, 1], logits[1, :len(stepped)], atol=1e-5)
        assert torch.allclose(torch.tensor(alone).reshape(-1, 4), logits[0], atol=1e-5)
        # The frozen backbones on uint8 / float frames.
        images = torch.randint(0, 256, (2, cfg["rgb_size_px"], cfg["rgb_size_px"], 3), generator=gen,
                               dtype=torch.uint8)
        depth_px = torch.rand(2, cfg["depth_size_px"], cfg["depth_size_px"], generator=gen)
        fr, fd = backbones.encode(images.numpy(), depth_px.numpy())
        cases["backbone_rgb_u8"] = [int(x) for x in images.reshape(-1)]
        cases["backbone_depth"] = _list(depth_px)
        cases["backbone_rgb_out"] = _list(fr)
        cases["backbone_depth_out"] = _list(fd)
    # Two clipped Adam steps at a large LR, then the logits and the loss.
    model.train()
    trainer = Trainer(model, lr=1e-2, clip=1.0)
    cases["train_lr"] = 1e-2
    cases["train_losses"] = [trainer.train_step(batch) for _ in range(2)]
    model.eval()
    with torch.no_grad():
        logits = model.forward_episodes(batch)
        cases["trained_logits"] = _list(logits)
        cases["trained_loss"] = inflection_loss(logits, batch).item()
    with open(os.path.join(outdir, "cases.json"), "w") as f:
        json.dump(cases, f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {outdir}: {num_params(model)} parameters", file=sys.stderr)


class CpuSteal:
    """The machine's CPU time stolen by the hypervisor while a bench ran (`/proc/stat`'s steal
    column, as `sasra bench` reports it in `cpu_steal`); Linux only."""

    @staticmethod
    def read():
        try:
            with open("/proc/stat") as f:
                fields = [int(x) for x in f.readline().split()[1:9]]
            return fields[7], sum(fields)
        except (OSError, ValueError, IndexError):
            return None

    def __init__(self):
        self.start = self.read()

    def annotate(self, report):
        end = self.read()
        if self.start and end:
            report["cpu_steal"] = round((end[0] - self.start[0]) / max(end[1] - self.start[1], 1), 3)
        return report


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="quick", choices=["tiny", "quick", "paper"])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--write-parity", metavar="DIR")
    ap.add_argument("--kinds", default="sasra,seq2seq,cma",
                    help="with --write-parity: which fixtures (sasra in DIR, the others in DIR/<kind>)")
    ap.add_argument("--model", default="sasra", choices=["sasra", "seq2seq", "cma"],
                    help="with --params: the model")
    ap.add_argument("--params", action="store_true", help="print the parameter count only")
    ap.add_argument("--profile", action="store_true", help="time the parts of a training iteration")
    ap.add_argument("--bench-encoders", action="store_true",
                    help="time the backbones over 160 frames and a pretraining step (sasra bench encoders)")
    args = ap.parse_args()
    if args.write_parity:
        for kind in args.kinds.split(","):
            if kind == "sasra":
                write_parity(args.write_parity)
            else:
                write_baseline_parity(os.path.join(args.write_parity, kind), kind)
    elif args.bench_encoders:
        steal = CpuSteal()
        print(json.dumps(steal.annotate(bench_encoders(args.preset, args.threads))))
    elif args.profile:
        profile(args.preset, args.threads)
    elif args.params:
        # As ModelConfig::preset: Seq2Seq without the previous action (VLN-CE's default).
        cfg = {**preset(args.preset), "kind": args.model,
               "use_prev_action": args.model != "seq2seq"}
        print(num_params({"sasra": Sasra, "seq2seq": Seq2Seq, "cma": Cma}[args.model](cfg)))
    else:
        steal = CpuSteal()
        print(json.dumps(steal.annotate(bench(args.preset, args.threads))))


if __name__ == "__main__":
    main()
