#!/usr/bin/env bash
# The medium scale, first the headline arms; re-run this script to resume.
cd /work/runs/medium
exec ./bin/sasra reproduce --scale medium --out repro --arms seq2seq,cma,sasra "$@"
