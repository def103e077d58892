#!/usr/bin/env bash
# One evaluation spread over a Slurm job array, then one merge: the merged stats.json,
# episodes.jsonl and predictions.json are those of one unsharded `sasra eval`, byte for byte.
#
#   PARTS=32 sbatch --array=0-31 tools/slurm_eval.sh --agent sasra \
#       --checkpoint runs/sasra/checkpoint.safetensors --split bench/val_unseen \
#       --scenes bench/scenes --out runs/sasra/eval
#   # when every task has finished (or as a dependent job: sbatch --dependency=afterok:<id>):
#   sasra eval merge runs/sasra/eval/part-* --out runs/sasra/eval
#
# Every task writes runs/.../part-<K>; a task that was preempted or failed is resubmitted with
# the same index (sbatch --array=<K> ...) and resumes from its journal. The arguments after
# the script are `sasra eval`'s, --out last-but-one or anywhere; the task index comes from
# SLURM_ARRAY_TASK_ID, the part count from PARTS (default: the array's size).
#SBATCH --job-name=sasra-eval
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
set -euo pipefail
k=${SLURM_ARRAY_TASK_ID:?run this as a Slurm array task (sbatch --array=0-N)}
n=${PARTS:-${SLURM_ARRAY_TASK_COUNT:?set PARTS to the number of parts}}
args=()
out=
while [ $# -gt 0 ]; do
    if [ "$1" = "--out" ]; then out=$2; shift 2; else args+=("$1"); shift; fi
done
[ -n "$out" ] || { echo "slurm_eval.sh: give sasra eval's --out" >&2; exit 2; }
exec "${SASRA:-sasra}" eval "${args[@]}" --out "$out/part-$k" --shard "$k/$n"
