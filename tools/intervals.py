#!/usr/bin/env python3
"""SR with its 95% Wilson interval and SPL / nDTW / NE means with 95% bootstrap intervals
(10,000 resamples of the episodes, seed 0) from `sasra eval`'s episodes.jsonl files (or
gzipped copies, `.jsonl.gz`).

    python3 tools/intervals.py runs/a/episodes.jsonl [more episodes.jsonl ...]
    python3 tools/intervals.py --paired runs/a/episodes.jsonl runs/b/episodes.jsonl
        # a - b in SR and SPL on the episodes both hold, 95% paired bootstrap interval

Dev tooling for the tables of docs/results.md; prints one Markdown row per file.
"""
import gzip
import json
import math
import random
import sys


def lines(path):
    """The lines of an episodes.jsonl, plain or gzipped (`.gz`)."""
    if path.endswith(".gz"):
        return gzip.open(path, "rt")
    return open(path)


def wilson(k, n, z=1.959964):
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def boot(xs, reps=10000, seed=0):
    rng = random.Random(seed)
    n = len(xs)
    means = sorted(sum(xs[rng.randrange(n)] for _ in range(n)) / n for _ in range(reps))
    return (means[int(0.025 * reps)], means[int(0.975 * reps) - 1])


def main():
    print("| file | episodes | SR [95% Wilson] | SPL [95% bootstrap] | nDTW | NE (m) | OS | steps |")
    print("|---|---|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        rows = [json.loads(l) for l in lines(path) if l.strip()]
        n = len(rows)
        get = lambda k: [float(r[k]) for r in rows]
        k = int(sum(get("success")))
        lo, hi = wilson(k, n)
        spl = get("spl")
        slo, shi = boot(spl)
        mean = lambda xs: sum(xs) / len(xs)
        print(
            f"| {path} | {n} | {k / n:.3f} ({k}/{n}; [{lo:.3f}, {hi:.3f}]) | "
            f"{mean(spl):.3f} [{slo:.3f}, {shi:.3f}] | {mean(get('ndtw')):.3f} | "
            f"{mean(get('distance_to_goal')):.2f} | {mean(get('oracle_success')):.3f} | "
            f"{mean(get('steps_taken')):.0f} |"
        )




def paired(a_path, b_path, reps=10000, seed=0):
    """Mean difference a - b of success and SPL over the episodes both files hold, with a 95%
    bootstrap interval over those episodes (paired: the same resampled episodes for both)."""
    load = lambda p: {r["episode_id"]: r for r in map(json.loads, lines(p)) if r}
    a, b = load(a_path), load(b_path)
    ids = sorted(set(a) & set(b))
    rng = random.Random(seed)
    out = []
    for key in ("success", "spl"):
        d = [float(a[i][key]) - float(b[i][key]) for i in ids]
        n = len(d)
        means = sorted(sum(d[rng.randrange(n)] for _ in range(n)) / n for _ in range(reps))
        out.append((key, sum(d) / n, means[int(0.025 * reps)], means[int(0.975 * reps) - 1]))
    return len(ids), out


if __name__ == "__main__":
    if sys.argv[1:2] == ["--paired"]:
        n, rows = paired(sys.argv[2], sys.argv[3])
        for key, mean, lo, hi in rows:
            print(f"{key}: {mean:+.3f} [{lo:+.3f}, {hi:+.3f}] over {n} paired episodes")
    else:
        main()
