#!/bin/bash
# Issue 9: navigation effect of pretrained encoders at the quick preset (TF only, same episodes, seed 0)
set -x
B=/work/runs/q9/sasra-bin
P=/work/runs/paper-bench
T="--bench $P --model sasra --preset quick --train-episodes 300 --val-episodes 48 --eval-batch 24 --max-epochs 3 --patience 2 --regime tf --min-lr 1e-4 --max-lr 1e-3 --shards 2 --seed 0"
arm=$1
if [ "$arm" = pre ]; then
  $B pretrain --bench $P --preset quick --out pre --frames 8000 --val-frames 1000 --epochs 10 > pre.log 2>&1 || exit 1
  $B train $T --backbones pre/backbones.safetensors --out train-pre > train-pre.log 2>&1 || exit 1
else
  $B train $T --out train-rand > train-rand.log 2>&1 || exit 1
fi
