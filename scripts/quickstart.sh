#!/usr/bin/env bash
# The README's main job: install the dependencies, build fdbench (Release) and run the paper's
# protocol at reduced scale (`fdbench paper --preset quick`): rollouts of the three learned
# stand-ins, Hide-and-Seek and every baseline, every table and figure, and the HTML report, all
# under runs/quick/ (ignored by git). The run took 27.7 minutes on 2 cores after the build
# (README), over its 20-minute target (issue 16).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DFDB_BUILD_TESTS=OFF -DFDB_BUILD_BENCHMARKS=ON
cmake --build build -j"$(nproc)"
out=${FDB_QUICK_OUT:-runs/quick}
./build/fdbench paper --preset quick --jobs "$(nproc)" --out "$out" --results "$out/results"
echo "report: $out/results/index.html (tables in $out/results/tables/)"
