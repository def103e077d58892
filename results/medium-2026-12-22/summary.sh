#!/usr/bin/env bash
# Per finished evaluation: SR (Wilson) and SPL, and the paired difference against Forward-Only.
cd "${REPRO:-/work/runs/medium/repro}"
for s in val_seen val_unseen; do
  for d in $(find eval -path "*seed_*/$s" -type d | sort); do
    [ -f $d/stats.json ] || continue
    a=${d#eval/}; a=${a%/$s}
    row=$(python3 /work/main/tools/intervals.py $d/episodes.jsonl | tail -1 | cut -d'|' -f4,5,9)
    f=eval/forward/seed_${a##*seed_}/$s/episodes.jsonl
    p=$(python3 /work/main/tools/intervals.py --paired $d/episodes.jsonl $f | tr '\n' ' ' | sed 's/ over 300 paired episodes//g')
    echo "| $s | $a |$row| $p |"
  done
done
