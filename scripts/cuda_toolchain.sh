#!/usr/bin/env bash
# Developer helper (never needed by the normal build or CI): installs a CUDA compiler from PyPI wheels into
# one prefix so that snake_ut's optional CUDA backend can be compiled on a machine without the CUDA toolkit.
#
# The CUDA 12 wheels (nvidia-cuda-nvcc-cu12 up to 12.9) ship ptxas and libnvvm but no nvcc driver, so this uses
# the CUDA 13 wheels, which lay out a whole toolkit under nvidia/cu13 (bin/nvcc, nvvm/bin/cicc, include, lib).
# Idempotent: when nvcc is already there and answers --version it only prints how to use it.
#
# Usage: scripts/cuda_toolchain.sh [PREFIX]        (default /opt/cuda-pip)
#   then: catkin_make ... -DCMAKE_CUDA_COMPILER=PREFIX/nvidia/cu13/bin/nvcc -DCMAKE_CUDA_ARCHITECTURES="80;90"
set -euo pipefail
prefix="${1:-/opt/cuda-pip}"
version="${CUDA_PIP_VERSION:-13.5.37}"
root="$prefix/nvidia/cu13"
nvcc="$root/bin/nvcc"

if [ -x "$nvcc" ] && "$nvcc" --version >/dev/null 2>&1; then
  echo "cuda_toolchain: $("$nvcc" --version | tail -n 2 | head -n 1) already in $root"
else
  python="/usr/bin/python3"
  [ -x "$python" ] || python="python3"
  mkdir -p "$prefix"
  # Pinned to one release so that compiler, nvvm, headers and runtime match.
  "$python" -m pip install --no-warn-script-location --upgrade --target "$prefix" \
    "nvidia-cuda-nvcc==$version" "nvidia-nvvm==$version" "nvidia-cuda-crt==$version" \
    "nvidia-cuda-runtime==$version" "nvidia-cuda-cccl"
  # Wheels carry the shared runtime only under its versioned name; the linker wants the plain one too.
  for so in "$root"/lib/libcudart.so.*; do
    [ -e "$so" ] && [ ! -e "$root/lib/libcudart.so" ] && ln -s "$(basename "$so")" "$root/lib/libcudart.so"
  done
  "$nvcc" --version | tail -n 2
fi
echo "cuda_toolchain: use -DCMAKE_CUDA_COMPILER=$nvcc -DCMAKE_CUDA_ARCHITECTURES=\"80;90\" (host compiler: gcc)"
