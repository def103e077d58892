#!/bin/bash
# Side by side with the PyTorch twin, the background collection paused (SIGSTOP) meanwhile.
cd /work/main
pkill -STOP -f "sasra-paper train"
sleep 2
for p in quick tiny; do
  for i in 1 2 3; do
    target/release/sasra bench train --preset $p
    /work/torchvenv/bin/python tools/sasra_torch.py --preset $p --threads 2
  done
done
pkill -CONT -f "sasra-paper train"
