#!/usr/bin/env bash
# Issue 10: one whole teacher-forcing epoch at the paper preset over the whole paper-size train
# split (10,819 episodes), collection included, 100 val_seen episodes. MODEL=... EXTRA=...
set -uo pipefail
S=${S:-/work/runs/sasra-paper}
B=/work/runs/paper-bench
O=/work/runs/paper-epoch
m=${MODEL:-seq2seq}
/usr/bin/time -f "%e s wall, %M KB peak" -o $O/$m.time $S train --model $m --preset paper --bench $B --regime tf \
   --val-episodes ${VAL:-100} --max-epochs 1 --seed 0 --out $O/$m ${EXTRA:-} > $O/$m.log 2>&1
echo "$m: rc $? $(cat $O/$m.time)"
