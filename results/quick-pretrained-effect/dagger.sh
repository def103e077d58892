#!/bin/bash
# DAgger round from each arm's teacher-forcing best (the earlier quick run's settings)
B=/work/runs/q9/sasra-bin
P=/work/runs/paper-bench
S=$P/scenes
arm=$1
$B train --bench $P --model sasra --preset quick --train-episodes 300 --val-episodes 48 --eval-batch 24 \
  --regime dagger --from train-$arm/best/checkpoint.safetensors --dagger-rounds 1 --dagger-epochs 2 \
  --dagger-episodes 150 --min-lr 1e-4 --max-lr 1e-3 --shards 2 --seed 0 --out dagger-$arm > dagger-$arm.log 2>&1 || exit 1
for split in val_seen val_unseen; do
  $B eval --agent sasra --checkpoint dagger-$arm/best/checkpoint.safetensors --split sub/$split --scenes $S \
    --out eval/dagger-$arm-$split --batch 25 > eval-dagger-$arm-$split.log 2>&1
done
echo done > dagger-$arm.done
