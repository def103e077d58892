#!/bin/bash
# After run2.sh: the instruction-shuffling control on the whole val_unseen, then the 300-episode pretrained SASRA (results/quick-pretrained-effect) on the whole val_unseen.
set -x
B=/work/runs/sasra-q
P=/work/runs/paper-bench
cd /work/runs/q10
while [ ! -f run2.done ]; do sleep 20; done
[ -d shuf-full/val_unseen ] || $B data shuffle --split $P/val_unseen --out shuf-full/val_unseen --seed 0 > shuf-full.log 2>&1
$B eval --agent sasra --checkpoint train-pre1500/best/checkpoint.safetensors --split shuf-full/val_unseen --scenes $P/scenes --out eval/pre1500-full-val_unseen-shuffled --batch 16 > eval-full-shuf.log 2>&1
$B eval --agent sasra --checkpoint /work/runs/q9/train-pre/best/checkpoint.safetensors --split $P/val_unseen --scenes $P/scenes --out eval/pre300-full-val_unseen --batch 16 > eval-full300.log 2>&1
echo done > run3.done
