#!/usr/bin/env bash
# Issue 10, after the Seq2Seq paper epoch: timed slices (40 episodes, 8 iterations) of the
# models with a map (each collects its own), then CMA's whole epoch on Seq2Seq's store
# (--store-from), checkpointed every 10 minutes so that it can go on in a later session.
set -uo pipefail
cd /work/runs
while pgrep -f "paper_full.sh" > /dev/null; do sleep 20; done
S=/work/runs/sasra-paper; O=/work/runs/paper-slice; mkdir -p $O
for m in sasra seq2seq-sm cma-sm; do
  [ -f $O/$m/results.json ] && grep -q '"finished": true' $O/$m/results.json && continue
  /usr/bin/time -f "%e s wall, %M KB peak" -o $O/$m.time $S train --model $m --preset paper --bench paper-bench --regime tf \
     --train-episodes 40 --val-episodes 1 --max-epochs 1 --seed 0 --out $O/$m > $O/$m.log 2>&1
  echo "$m: rc $? $(cat $O/$m.time)"
done
MODEL=cma EXTRA="--store-from /work/runs/paper-epoch/seq2seq --save-every 10" ./paper_full.sh
