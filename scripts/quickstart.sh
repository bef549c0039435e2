#!/usr/bin/env bash
# The README's main job: install the dependencies, build fdbench (Release) and collect a small
# LIBERO-10 task 0 dataset with two rendered videos, then print its summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DFDB_BUILD_TESTS=OFF -DFDB_BUILD_BENCHMARKS=ON
cmake --build build -j"$(nproc)"
out=${FDB_QUICK_OUT:-runs/quick}
./build/fdbench collect --suite libero10 --task 0 --policy scripted --episodes 20 --seed 0 \
  --video 2 --jobs "$(nproc)" --out "$out"
./build/fdbench info "$out"
echo "videos: $out/videos/"
