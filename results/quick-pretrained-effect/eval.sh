#!/bin/bash
B=/work/runs/q9/sasra-bin
S=/work/runs/paper-bench/scenes
for split in val_seen val_unseen; do
  for arm in pre rand; do
    $B eval --agent sasra --checkpoint train-$arm/best/checkpoint.safetensors --split sub/$split --scenes $S --out eval/$arm-$split --batch 25 > eval-$arm-$split.log 2>&1
  done
  $B eval --agent forward --split sub/$split --scenes $S --out eval/forward-$split > eval-forward-$split.log 2>&1
done
echo done > eval.done
