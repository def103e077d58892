#!/bin/bash
# After run.sh: the controls and the whole val_unseen for the 1,500-episode SASRA.
set -x
B=/work/runs/sasra-q
P=/work/runs/paper-bench
S=$P/scenes
cd /work/runs/q10
while [ ! -f run.done ]; do sleep 20; done
CK=train-pre1500/best/checkpoint.safetensors
$B data shuffle --split /work/runs/q9/sub/val_unseen --out shuf/val_unseen --seed 0 > shuf.log 2>&1
$B eval --agent sasra --checkpoint $CK --split shuf/val_unseen --scenes $S --out eval/pre1500-val_unseen-shuffled --batch 25 > eval-shuf.log 2>&1
for split in val_seen val_unseen; do
  $B eval --agent forward --split /work/runs/q9/sub/$split --scenes $S --out eval/forward-$split > eval-fwd-$split.log 2>&1
done
$B eval --agent forward --split $P/val_unseen --scenes $S --out eval/forward-full-val_unseen > eval-fwd-full.log 2>&1
$B eval --agent sasra --checkpoint $CK --split $P/val_unseen --scenes $S --out eval/pre1500-full-val_unseen --batch 16 > eval-full.log 2>&1
echo done > run2.done
