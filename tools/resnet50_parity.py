#!/usr/bin/env python3
"""The fixture of crates/model/tests/resnet50.rs: torchvision's own ResNet-50 at full size.

Development tooling only: no Rust test runs this script; the test reads what it writes. Needs
torch, torchvision and numpy (tools/requirements-dev.txt).

    python3 tools/resnet50_parity.py crates/model/tests/data/resnet50/expected.json

A full-size state dict is about 100 MB, too much to commit. So every tensor of torchvision's
real `resnet50().state_dict()` (weights, biases, BN running statistics, num_batches_tracked) is
set from a formula of its name and flat index that the Rust test computes too (`value` below),
and only torchvision's tensor names, shapes and dtypes, the outputs and the formula go into the
fixture. The Rust test writes a safetensors file with exactly those names, shapes, dtypes and
values, loads it with `ResNet::load_torchvision`, and compares what `Backbones::encode_frames`
returns with what torchvision's modules compute here.

The formula: h(name, i) is SplitMix64's output for the state `fnv1a64(name) + (i + 1) * gamma`
(wrapping u64), k = h >> 40 (24 bits), c = (2 k + 1 - 2^24) / 2^24 in (-1, 1) and u = k / 2^24
in [0, 1), all exact in f64; each value is computed in f64 and rounded once to f32:

    int64 tensors (num_batches_tracked)      h >> 48
    rank >= 2 (conv, linear weights)         c * sqrt(6 / fan_in), fan_in = prod(shape[1:])
    *.running_var                            1 + 0.5 c
    *.running_mean, *.bias                   0.1 c
    other *.weight (batch-norm scales)       0.75 + 0.25 c

Conv weights of He's variance 2 / fan_in keep activations at the same scale through
conv + ReLU; the BN scales below 1 keep the residual sums from growing block by block.

The inputs: `frames` RGB frames of `size` x `size` pixels, HWC RGB8, byte = h("input.rgb", i)
>> 56, normalised as Backbones does (x / 255, minus ImageNet's mean, over its std, in f32);
depth frames of the same size, value = u of h("input.depth", i), flat over [frame, row, col].

The outputs, computed in float64 (the weights and inputs are exact f32 values, so this is the
exact answer to float64 precision) and, for the tolerance, in float32 as well:

- RGB: the trunk (conv1 .. layer4) then adaptive average pooling to 7 x 7, what
  `Backbones::forward` does with the torchvision ResNet-50: [frames, 2048, 7, 7]. Stored: every
  `stride`-th value of the flat output, each channel's mean over the 7 x 7 grid, and the whole
  tensor's mean, mean |x|, min and max.
- depth: a ResNet-50 whose conv1 takes 1 channel (torchvision's module with conv1 replaced;
  otherwise the same names), then `compress` (a 1x1 conv 2048 -> depth_channels with bias, not
  part of torchvision; its values from the same formula under the names `compress.weight` and
  `compress.bias`), ReLU, adaptive average pooling to 4 x 4 (`DepthResNet::forward`): every
  value of [frames, depth_channels, 4, 4].

Also stored, for the test's tolerance: how far PyTorch's own float32 answer is from the float64
one, and how far the RGB output moves (float64) when the stem's weights are 1e-4 larger.
"""

import argparse
import json
import math
import sys

import numpy as np
import torch
import torch.nn.functional as F
import torchvision

GAMMA = np.uint64(0x9E3779B97F4A7C15)
MIX1 = np.uint64(0xBF58476D1CE4E5B9)
MIX2 = np.uint64(0x94D049BB133111EB)
# A few tensors' first values as torchvision's module holds them after loading (float32 as their
# bit patterns, so no decimal rounding comes between), to check the formula on its own.
SAMPLES = (
    "conv1.weight",
    "bn1.weight",
    "bn1.bias",
    "bn1.running_mean",
    "bn1.running_var",
    "bn1.num_batches_tracked",
    "layer4.2.conv3.weight",
    "fc.weight",
)
IMAGENET_MEAN = np.array([0.485, 0.456, 0.406], dtype=np.float32)
IMAGENET_STD = np.array([0.229, 0.224, 0.225], dtype=np.float32)


def fnv1a(name):
    h = 0xCBF29CE484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001B3) % (1 << 64)
    return h


def hashes(name, n):
    z = np.uint64(fnv1a(name)) + (np.arange(n, dtype=np.uint64) + np.uint64(1)) * GAMMA
    z = (z ^ (z >> np.uint64(30))) * MIX1
    z = (z ^ (z >> np.uint64(27))) * MIX2
    return z ^ (z >> np.uint64(31))


def centered(name, n):
    k = (hashes(name, n) >> np.uint64(40)).astype(np.float64)
    return (2.0 * k + 1.0 - 2.0**24) / 2.0**24


def unit(name, n):
    return (hashes(name, n) >> np.uint64(40)).astype(np.float64) / 2.0**24


def value(name, shape, dtype):
    n = math.prod(shape)
    if dtype == torch.int64:
        return torch.from_numpy((hashes(name, n) >> np.uint64(48)).astype(np.int64).reshape(shape))
    c = centered(name, n)
    if len(shape) >= 2:
        v = c * math.sqrt(6.0 / math.prod(shape[1:]))
    elif name.endswith("running_var"):
        v = 1.0 + 0.5 * c
    elif name.endswith("running_mean") or name.endswith("bias"):
        v = 0.1 * c
    elif name.endswith("weight"):
        v = 0.75 + 0.25 * c
    else:
        sys.exit(f"no formula for {name}")
    return torch.from_numpy(v.astype(np.float32).reshape(shape))


def bits(t):
    if t.dtype == torch.int64:
        return t.tolist()
    return t.numpy().view(np.uint32).tolist()


def fill(module):
    """Sets every tensor of the module's state dict from the formula; returns the layout."""
    sd = module.state_dict()
    module.load_state_dict({k: value(k, tuple(t.shape), t.dtype) for k, t in sd.items()})
    return [[k, list(t.shape), str(t.dtype).removeprefix("torch.")] for k, t in sd.items()]


def trunk(m, x):
    x = m.maxpool(m.relu(m.bn1(m.conv1(x))))
    for stage in (m.layer1, m.layer2, m.layer3, m.layer4):
        x = stage(x)
    return x


def inputs(frames, size):
    rgb = (hashes("input.rgb", frames * size * size * 3) >> np.uint64(56)).astype(np.uint8)
    rgb = rgb.reshape(frames, size, size, 3).astype(np.float32) / np.float32(255.0)
    rgb = ((rgb - IMAGENET_MEAN) / IMAGENET_STD).transpose(0, 3, 1, 2)
    depth = unit("input.depth", frames * size * size).astype(np.float32)
    return torch.from_numpy(np.ascontiguousarray(rgb)), torch.from_numpy(
        depth.reshape(frames, 1, size, size)
    )


def short(values):
    """Nine significant digits: every f32 value survives, the fixture stays small."""
    return [float(f"{x:.9g}") for x in values]


def stats(t):
    return {
        "mean": t.mean().item(),
        "mean_abs": t.abs().mean().item(),
        "min": t.min().item(),
        "max": t.max().item(),
        "zero_fraction": (t == 0).double().mean().item(),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="the fixture to write (expected.json)")
    ap.add_argument("--frames", type=int, default=2)
    ap.add_argument("--size", type=int, default=72)
    ap.add_argument("--depth-channels", type=int, default=128)
    ap.add_argument("--stride", type=int, default=97)
    args = ap.parse_args()
    torch.set_num_threads(2)

    rgb_net = torchvision.models.resnet50()
    rgb_layout = fill(rgb_net)
    depth_net = torchvision.models.resnet50()
    depth_net.conv1 = torch.nn.Conv2d(1, 64, kernel_size=7, stride=2, padding=3, bias=False)
    depth_layout = fill(depth_net)
    sd = rgb_net.state_dict()
    samples = {k: bits(sd[k].flatten()[:4]) for k in SAMPLES}
    compress = torch.nn.Conv2d(2048, args.depth_channels, 1)
    compress.weight.data = value("compress.weight", tuple(compress.weight.shape), torch.float32)
    compress.bias.data = value("compress.bias", tuple(compress.bias.shape), torch.float32)
    for m in (rgb_net, depth_net, compress):
        m.eval()

    rgb_in, depth_in = inputs(args.frames, args.size)
    out = {}
    with torch.no_grad():
        for dtype in (torch.float64, torch.float32):
            for m in (rgb_net, depth_net, compress):
                m.to(dtype)
            features = trunk(rgb_net, rgb_in.to(dtype))
            rgb = F.adaptive_avg_pool2d(features, 7)
            d = trunk(depth_net, depth_in.to(dtype))
            depth = F.adaptive_avg_pool2d(F.relu(compress(d)), 4)
            out[dtype] = (features, rgb, d, depth)
    features, rgb, d, depth = out[torch.float64]
    with torch.no_grad():
        # What a small real difference does: the stem's weights 1e-4 larger, in float64.
        for m in (rgb_net, depth_net, compress):
            m.to(torch.float64)
        rgb_net.conv1.weight.mul_(1.0 + 1e-4)
        nudged = F.adaptive_avg_pool2d(trunk(rgb_net, rgb_in.double()), 7)
        sensitivity = (nudged - rgb).abs().max().item()
    for what, t in (("rgb trunk", features), ("rgb", rgb), ("depth trunk", d), ("depth", depth)):
        print(what, list(t.shape), stats(t), file=sys.stderr)

    def err(a, b):
        return (a.double() - b).abs().max().item()

    f32 = out[torch.float32]
    fixture = {
        "command": "python3 tools/resnet50_parity.py " + " ".join(sys.argv[1:]),
        "torch": torch.__version__,
        "torchvision": torchvision.__version__,
        "frames": args.frames,
        "size_px": args.size,
        "depth_channels": args.depth_channels,
        "samples": samples,
        "rgb_tensors": rgb_layout,
        "depth_tensors": depth_layout,
        "torch_f32_max_abs_error": {"rgb": err(f32[1], rgb), "depth": err(f32[3], depth)},
        "sensitivity": {"rgb_stem_weights_times_1_plus_1e-4": sensitivity},
        "rgb": {
            "shape": list(rgb.shape),
            "stride": args.stride,
            "subsample": short(rgb.flatten()[:: args.stride].tolist()),
            "channel_means": short(rgb.mean(dim=(2, 3)).flatten().tolist()),
            "stats": stats(rgb),
        },
        "depth": {"shape": list(depth.shape), "values": short(depth.flatten().tolist()), "stats": stats(depth)},
    }
    print("torch f32 vs f64:", fixture["torch_f32_max_abs_error"], file=sys.stderr)
    print("sensitivity:", fixture["sensitivity"], file=sys.stderr)
    with open(args.out, "w") as f:
        json.dump(fixture, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
