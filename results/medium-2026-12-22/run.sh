#!/usr/bin/env bash
# The medium scale on this machine, taking what was finished elsewhere; re-run to resume.
cd /work/runs/medium
exec ./bin/sasra reproduce --scale medium --out repro --take /work/main/results/medium-2026-12-22 \
    --arms sasra-no-sm,sasra-no-had,seq2seq,cma,sasra "$@"
