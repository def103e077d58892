"""VLN-CE's Seq2Seq baseline in our own words, trained by teacher forcing through
``sasra.VectorEnv`` and judged by ``sasra.evaluate``: the loop a VLN-CE user writes, on sasra's
simulator. Needs torch (``pip install torch``); a few minutes on 2 cores at the defaults.

    python examples/seq2seq.py --bench /tmp/bench --out /tmp/seq2seq

What differs from VLN-CE's Seq2Seq (``vlnce_baselines/models/seq2seq_policy.py``), to fit a
laptop: the instruction embeddings are learned (VLN-CE: frozen GloVe), the depth and RGB
encoders are two small CNNs trained with the rest (VLN-CE: a DD-PPO ResNet-50 on depth and an
ImageNet ResNet-50 on RGB, both frozen), images are 64 px (VLN-CE: 256 depth, 224 RGB), the
GRU is 128 wide (VLN-CE: 512). As in VLN-CE: an LSTM instruction encoder whose last state
joins the visual features, a GRU state over them, a linear action head, cross-entropy with
inflection weighting (coefficient 3.2) under teacher forcing, Adam (at 1e-3 here, VLN-CE's
2.5e-4 being meant for far more iterations), no previous action input (VLN-CE's
``use_prev_action`` default).
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import sasra

SIZE = 64
CONFIG = {"rgb_size_px": SIZE, "depth_size_px": SIZE}
SENSORS = ["rgb", "depth"]


class Seq2Seq(nn.Module):
    def __init__(self, vocab: int, hidden: int = 128):
        super().__init__()
        self.embed = nn.Embedding(vocab, 50, padding_idx=0)
        self.instruction = nn.LSTM(50, hidden, batch_first=True)
        self.depth = conv_encoder(1, 64)
        self.rgb = conv_encoder(3, 64)
        self.state = nn.GRUCell(hidden + 128, hidden)
        self.head = nn.Linear(hidden, 4)
        self.hidden = hidden

    def encode_instruction(self, tokens: torch.Tensor) -> torch.Tensor:
        lengths = (tokens != 0).sum(1).clamp(min=1).cpu()
        packed = nn.utils.rnn.pack_padded_sequence(
            self.embed(tokens), lengths, batch_first=True, enforce_sorted=False
        )
        _, (h, _) = self.instruction(packed)
        return h[-1]

    def step(self, instr, depth, rgb, h):
        depth = depth.permute(0, 3, 1, 2)
        rgb = rgb.permute(0, 3, 1, 2).float() / 255.0
        x = torch.cat([instr, self.depth(depth), self.rgb(rgb)], 1)
        h = self.state(x, h)
        return self.head(h), h


def conv_encoder(channels: int, out: int) -> nn.Module:
    return nn.Sequential(
        nn.Conv2d(channels, 16, 5, stride=2), nn.ReLU(),
        nn.Conv2d(16, 32, 5, stride=2), nn.ReLU(),
        nn.Conv2d(32, 32, 3, stride=2), nn.ReLU(),
        nn.AdaptiveAvgPool2d(2), nn.Flatten(), nn.Linear(128, out), nn.ReLU(),
    )


def collect(split: str, scenes: str, num_envs: int):
    """Every episode of the split walked by the expert (VLN-CE's teacher forcing data):
    per episode, its tokens and a (T, ...) array of each observation with the expert's
    actions. VLN-CE's loop: auto_reset_done=False, reset_at, pause_at once an episode repeats."""
    envs = sasra.VectorEnv(split, scenes, num_envs, config=CONFIG, sensors=SENSORS,
                           auto_reset_done=False)
    obs = envs.reset()
    frames = [[o] for o in obs]
    episodes, seen = [], set()
    while envs.num_envs > 0:
        actions = [int(o["shortest_path_sensor"][0]) for o in obs]
        outputs = envs.step(actions)
        current = envs.current_episodes()
        obs = [o for o, _, _, _ in outputs]
        for i in range(envs.num_envs):
            frames[i][-1]["action"] = actions[i]
        for i in reversed(range(envs.num_envs)):
            if not outputs[i][2]:
                frames[i].append(obs[i])
                continue
            seen.add(current[i].episode_id)
            steps = frames[i]
            episodes.append({
                "tokens": steps[0]["instruction"],
                "depth": np.stack([s["depth"] for s in steps]),
                "rgb": np.stack([s["rgb"] for s in steps]),
                "actions": np.array([s["action"] for s in steps]),
            })
            first = envs.reset_at(i)[0]
            if envs.current_episodes()[i].episode_id in seen:
                envs.pause_at(i)
                del obs[i], frames[i]
            else:
                obs[i], frames[i] = first, [first]
    envs.close()
    return episodes


def inflection_weights(actions: torch.Tensor, coefficient: float = 3.2) -> torch.Tensor:
    """VLN-CE's inflection weighting: steps whose action differs from the previous one weigh
    ``coefficient``, the others 1 (the first step counts as an inflection)."""
    changed = torch.ones_like(actions, dtype=torch.bool)
    changed[:, 1:] = actions[:, 1:] != actions[:, :-1]
    return torch.where(changed, coefficient, 1.0)


def train(model, episodes, epochs: int, batch: int, lr: float, seed: int, log):
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    rng = np.random.default_rng(seed)
    for epoch in range(epochs):
        order = rng.permutation(len(episodes))
        losses = []
        for b in range(0, len(order), batch):
            chunk = [episodes[i] for i in order[b:b + batch]]
            T = max(len(e["actions"]) for e in chunk)
            n = len(chunk)
            depth = torch.zeros(n, T, SIZE, SIZE, 1)
            rgb = torch.zeros(n, T, SIZE, SIZE, 3, dtype=torch.uint8)
            actions = torch.zeros(n, T, dtype=torch.long)
            mask = torch.zeros(n, T)
            for k, e in enumerate(chunk):
                t = len(e["actions"])
                depth[k, :t] = torch.from_numpy(e["depth"])
                rgb[k, :t] = torch.from_numpy(e["rgb"])
                actions[k, :t] = torch.from_numpy(e["actions"])
                mask[k, :t] = 1
            tokens = torch.from_numpy(np.stack([e["tokens"] for e in chunk]))
            instr = model.encode_instruction(tokens)
            h = torch.zeros(n, model.hidden)
            logits = []
            for t in range(T):
                out, h = model.step(instr, depth[:, t], rgb[:, t], h)
                logits.append(out)
            logits = torch.stack(logits, 1)
            weights = inflection_weights(actions) * mask
            ce = F.cross_entropy(logits.reshape(-1, 4), actions.reshape(-1), reduction="none")
            loss = (ce * weights.reshape(-1)).sum() / weights.sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        log(f"epoch {epoch + 1}/{epochs}: loss {np.mean(losses):.4f}")


class Policy:
    """The trained model as ``sasra.evaluate`` calls it: one hidden state per slot of the
    wave, the instruction encoded at the wave's start, greedy actions."""

    def __init__(self, model):
        self.model = model.eval()

    def start(self, episodes):
        tokens = np.zeros((len(episodes), sasra.INSTRUCTION_LENGTH), dtype=np.int64)
        for i, e in enumerate(episodes):
            t = list(e.instruction.instruction_tokens)[: sasra.INSTRUCTION_LENGTH]
            tokens[i, : len(t)] = t
        with torch.no_grad():
            self.instr = self.model.encode_instruction(torch.from_numpy(tokens))
        self.h = torch.zeros(len(episodes), self.model.hidden)

    def __call__(self, obs, slots):
        rows = torch.tensor(slots)
        with torch.no_grad():
            logits, h = self.model.step(
                self.instr[rows], torch.from_numpy(obs["depth"]),
                torch.from_numpy(obs["rgb"]), self.h[rows],
            )
        self.h[rows] = h
        return logits.argmax(1).tolist()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--bench", type=Path, required=True, help="benchmark directory (made if absent)")
    p.add_argument("--out", type=Path, required=True, help="where the evaluations go")
    p.add_argument("--preset", default="tiny")
    p.add_argument("--epochs", type=int, default=25)
    p.add_argument("--batch", type=int, default=6)
    p.add_argument("--lr", type=float, default=1e-3,
                   help="Adam's learning rate (VLN-CE: 2.5e-4, for far more iterations)")
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    t0 = time.time()
    log = lambda m: print(f"[{time.time() - t0:6.1f} s] {m}", flush=True)
    if not (a.bench / "benchmark.json").exists():
        sasra.generate_benchmark(a.bench, a.preset, seed=a.seed)
        log(f"generated the {a.preset} benchmark in {a.bench}")
    scenes = str(a.bench / "scenes")
    vocab = len(sasra.read_episodes(a.bench / "train" / "train.json.gz")["instruction_vocab"]["word_list"])
    episodes = collect(str(a.bench / "train"), scenes, a.envs)
    frames = sum(len(e["actions"]) for e in episodes)
    log(f"collected {len(episodes)} expert episodes ({frames} frames) through VectorEnv")
    torch.manual_seed(a.seed)
    model = Seq2Seq(vocab)
    train(model, episodes, a.epochs, a.batch, a.lr, a.seed, log)
    results = {}
    for split in ["train", "val_seen", "val_unseen"]:
        stats = sasra.evaluate(
            Policy(model), str(a.bench / split), scenes, a.out / split,
            config=CONFIG, sensors=SENSORS, batch=8, name="seq2seq-torch",
        )
        results[split] = stats
        log(f"{split}: SR {stats['success']:.3f} SPL {stats['spl']:.3f} "
            f"NE {stats['distance_to_goal']:.2f} m over {stats['num_episodes']} episodes "
            f"-> {a.out / split / 'stats.json'}")
    (a.out / "summary.json").write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
