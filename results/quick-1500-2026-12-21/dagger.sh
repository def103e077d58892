#!/bin/bash
# One DAgger round from the 1,500-episode teacher-forcing best (the paper's next stage), then its evaluation on the same 100 + 100 episodes.
set -x
B=/work/runs/sasra-q
P=/work/runs/paper-bench
cd /work/runs/q10
T="--bench $P --model sasra --preset quick --train-episodes 1500 --val-episodes 48 --eval-batch 24 --regime dagger --min-lr 1e-4 --max-lr 1e-3 --shards 2 --seed 0"
$B train $T --from train-pre1500/best/checkpoint.safetensors --dagger-rounds 1 --dagger-epochs 1 --dagger-episodes 300 --store-from train-pre1500 --out dagger-pre1500 > dagger.log 2>&1 || exit 1
for split in val_seen val_unseen; do
  $B eval --agent sasra --checkpoint dagger-pre1500/best/checkpoint.safetensors --split /work/runs/q9/sub/$split --scenes $P/scenes --out eval/dagger1500-$split --batch 25 > eval-dagger-$split.log 2>&1
done
echo done > dagger.done
