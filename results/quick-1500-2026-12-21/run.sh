#!/bin/bash
# SASRA at the quick preset, pretrained encoders, 1,500 training episodes (5x the 300 of results/quick-pretrained-effect), seed 0
set -x
B=/work/runs/sasra-q
P=/work/runs/paper-bench
cd /work/runs/q10
T="--bench $P --model sasra --preset quick --train-episodes 1500 --val-episodes 48 --eval-batch 24 --max-epochs 3 --patience 2 --regime tf --min-lr 1e-4 --max-lr 1e-3 --shards 2 --seed 0"
$B train $T --backbones /work/runs/q9/pre/backbones.safetensors --out train-pre1500 > train.log 2>&1 || exit 1
S=$P/scenes
for split in val_seen val_unseen; do
  $B eval --agent sasra --checkpoint train-pre1500/best/checkpoint.safetensors --split /work/runs/q9/sub/$split --scenes $S --out eval/pre1500-$split --batch 25 > eval-$split.log 2>&1
done
echo done > run.done
