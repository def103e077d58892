#!/bin/bash
# AVX-512 gemm kernels (x86-v4) against the AVX2 build and PyTorch, the background training paused.
P=${1:-quick}; N=${2:-3}
cd /work/main
pkill -STOP -f "sasra-q train"
sleep 2
for i in $(seq $N); do
  echo "avx2 $(/work/runs/sasra-q bench train --preset $P)"
  echo "v4 $(/work/runs/sasra-v4 bench train --preset $P)"
  echo "torch $(/work/torchvenv/bin/python tools/sasra_torch.py --preset $P --threads 2 | tail -1)"
done
pkill -CONT -f "sasra-q train"
