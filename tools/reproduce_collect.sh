#!/usr/bin/env bash
# The finished parts of a reproduction, collected for the repository or another machine: the
# run files of every finished training run (not its checkpoints or feature store), every
# evaluation's stats and gzipped episodes, the pretraining's results and the report when there
# is one. `sasra reproduce --take DST` on another machine (or after the disk was lost) takes
# them and computes only the rest.
# Usage: tools/reproduce_collect.sh /work/runs/medium/repro results/medium-2026-12-22
set -euo pipefail
src=${1:?the reproduction directory}
dst=${2:?the collection directory}
mkdir -p "$dst"
dst=$(cd "$dst" && pwd)
cd "$src"
cp reproduce.json "$dst/"
for f in pretrain/results.json bench/benchmark.json; do
    if [ -f "$f" ]; then
        mkdir -p "$dst/$(dirname "$f")"
        cp "$f" "$dst/$f"
    fi
done
for run in runs/*/seed_*/*; do
    # Finished runs only: an unfinished one resumes where it runs, from its checkpoints.
    grep -q '"finished": true' "$run/state.json" 2>/dev/null || continue
    mkdir -p "$dst/$run"
    cp "$run/run.json" "$run/results.json" "$run/state.json" "$dst/$run/"
    gzip -9 -n -c "$run/log.jsonl" > "$dst/$run/log.jsonl.gz"
done
find eval -name stats.json | sort | while read -r stats; do
    d=$(dirname "$stats")
    [ -f "$d/episodes.jsonl" ] || continue
    mkdir -p "$dst/$d"
    cp "$stats" "$dst/$d/"
    gzip -9 -n -c "$d/episodes.jsonl" > "$dst/$d/episodes.jsonl.gz"
done
for f in table1.md table2.md comparisons.md tables.csv comparisons.csv timer_control.csv report.json; do
    if [ -f "$f" ]; then cp "$f" "$dst/"; fi
done
echo "collected into $dst"
