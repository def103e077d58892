#!/usr/bin/env python3
"""Converts a torchvision ResNet-50 state dict (a `.pth` file) to the safetensors file that
`sasra train --backbone resnet50 --rgb-weights` / `--depth-weights` read.

User tooling only (the product never runs Python); needs torch. The safetensors file is
written here by hand (an 8-byte little-endian header length, a JSON header padded with spaces
to 8 bytes, then each tensor's little-endian data), so the `safetensors` package is not needed.

    # ImageNet weights for the RGB trunk (torchvision caches them under ~/.cache/torch):
    python3 tools/torchvision_weights.py resnet50-11ad3fa6.pth resnet50_rgb.safetensors
    # the same trunk for depth, its stem summed over the three colour channels:
    python3 tools/torchvision_weights.py resnet50-11ad3fa6.pth resnet50_depth.safetensors --depth

A `.pth` that holds a whole checkpoint rather than a state dict is read from its
`state_dict` or `model` entry. `fc.*` is dropped (sasra ignores it anyway). DD-PPO's depth
encoder (GroupNorm, its own names) is another layout and is not converted by this script.
"""

import argparse
import json
import struct
import sys

import torch

DTYPES = {torch.float32: "F32", torch.int64: "I64", torch.float16: "F16"}


def state_dict(path):
    obj = torch.load(path, map_location="cpu", weights_only=True)
    for key in ("state_dict", "model"):
        if isinstance(obj, dict) and key in obj and isinstance(obj[key], dict):
            obj = obj[key]
    if not isinstance(obj, dict):
        sys.exit(f"{path}: expected a state dict (name -> tensor), found {type(obj).__name__}")
    # DataParallel checkpoints prefix every name with `module.`.
    return {k.removeprefix("module."): v for k, v in obj.items()}


def write_safetensors(path, tensors):
    header, chunks, offset = {}, [], 0
    for name in sorted(tensors):
        t = tensors[name].detach().contiguous().cpu()
        if t.dtype not in DTYPES:
            t = t.to(torch.float32)
        data = t.numpy().astype(t.numpy().dtype.newbyteorder("<")).tobytes()
        header[name] = {
            "dtype": DTYPES[t.dtype],
            "shape": list(t.shape),
            "data_offsets": [offset, offset + len(data)],
        }
        chunks.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":"))
    text += " " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text.encode())
        for c in chunks:
            f.write(c)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pth", help="torchvision ResNet-50 state dict (.pth)")
    ap.add_argument("out", help="safetensors file to write")
    ap.add_argument(
        "--depth",
        action="store_true",
        help="make a one-channel stem (conv1 summed over RGB) for --depth-weights",
    )
    a = ap.parse_args()
    sd = {k: v for k, v in state_dict(a.pth).items() if not k.startswith("fc.")}
    if "conv1.weight" not in sd:
        sys.exit(f"{a.pth}: no `conv1.weight`: not a torchvision ResNet state dict")
    if a.depth:
        sd["conv1.weight"] = sd["conv1.weight"].sum(dim=1, keepdim=True)
    write_safetensors(a.out, sd)
    print(f"wrote {a.out}: {len(sd)} tensors, conv1.weight {list(sd['conv1.weight'].shape)}")


if __name__ == "__main__":
    main()
