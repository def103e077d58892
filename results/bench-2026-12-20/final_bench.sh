#!/bin/bash
# Clean side-by-side measurements: everything else paused.
cd /work/main
pkill -STOP -f sasra-bin
sleep 2
for p in tiny quick paper; do
  for i in 1 2 3; do
    target/release/sasra bench encoders --preset $p
    /work/torchvenv/bin/python tools/sasra_torch.py --bench-encoders --preset $p --threads 2
  done
done
for p in quick tiny; do
  for i in 1 2 3; do
    target/release/sasra bench train --preset $p
    /work/torchvenv/bin/python tools/sasra_torch.py --preset $p --threads 2
  done
done
pkill -CONT -f sasra-bin
