#!/usr/bin/env python3
"""Writes a seeded subset of a VLN-CE split (episodes and ground truth) for a measurement.

    python3 tools/subset_split.py <bench>/val_unseen <out>/val_unseen N SEED

Reads <split>/<name>.json.gz and <name>_gt.json.gz, keeps N episodes drawn with Python's
random.Random(SEED).sample (file order kept), writes the same two files under <out>.
Dev tooling for the measurements of docs/results.md; the product never needs Python.
"""
import gzip
import json
import os
import random
import sys


def main():
    src, dst, n, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    name = os.path.basename(os.path.normpath(src))
    with gzip.open(os.path.join(src, f"{name}.json.gz"), "rt") as f:
        data = json.load(f)
    with gzip.open(os.path.join(src, f"{name}_gt.json.gz"), "rt") as f:
        gt = json.load(f)
    keep = sorted(random.Random(seed).sample(range(len(data["episodes"])), n))
    data["episodes"] = [data["episodes"][i] for i in keep]
    ids = {str(e["episode_id"]) for e in data["episodes"]}
    gt = {k: v for k, v in gt.items() if k in ids}
    os.makedirs(dst, exist_ok=True)
    with gzip.open(os.path.join(dst, f"{name}.json.gz"), "wt") as f:
        json.dump(data, f)
    with gzip.open(os.path.join(dst, f"{name}_gt.json.gz"), "wt") as f:
        json.dump(gt, f)
    print(f"{len(keep)} episodes of {src} -> {dst}")


if __name__ == "__main__":
    main()
