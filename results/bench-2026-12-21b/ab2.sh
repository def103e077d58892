#!/bin/bash
# Ours (AVX2 build) against PyTorch, alternated, the background training paused.
cd /work/main
pkill -STOP -f "sasra-q train"
sleep 2
for P in tiny paper; do
for i in 1 2 3; do
  echo "ours $(/work/runs/sasra-q bench train --preset $P)"
  echo "torch $(/work/torchvenv/bin/python tools/sasra_torch.py --preset $P --threads 2 | tail -1)"
done
done
pkill -CONT -f "sasra-q train"
