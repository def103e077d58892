#!/usr/bin/env bash
# Copies the finished parts of a medium reproduction into this folder (run files, every
# evaluation's stats and gzipped episodes, the pretraining's results, the report when there
# is one). Usage: results/medium-2026-12-22/collect.sh /work/runs/medium/repro
set -euo pipefail
src=${1:?the reproduction directory}
dst=$(cd "$(dirname "$0")" && pwd)
cd "$src"
cp reproduce.json "$dst/" 2>/dev/null || true
for f in pretrain/results.json bench/benchmark.json; do
    [ -f "$f" ] && mkdir -p "$dst/$(dirname "$f")" && cp "$f" "$dst/$f"
done
for run in runs/*/seed_*/*; do
    [ -f "$run/results.json" ] || continue
    mkdir -p "$dst/$run"
    cp "$run/run.json" "$run/results.json" "$run/state.json" "$dst/$run/"
    gzip -9 -n -c "$run/log.jsonl" > "$dst/$run/log.jsonl.gz"
done
for stats in $(find eval -name stats.json | sort); do
    d=$(dirname "$stats")
    mkdir -p "$dst/$d"
    cp "$stats" "$dst/$d/"
    gzip -9 -n -c "$d/episodes.jsonl" > "$dst/$d/episodes.jsonl.gz"
done
for f in table1.md table2.md comparisons.md tables.csv comparisons.csv timer_control.csv report.json; do
    [ -f "$f" ] && cp "$f" "$dst/"
done
echo "collected into $dst"
