#!/usr/bin/env bash
# The README's test command: install the dependencies, build everything (Release, tests and
# benchmarks) and run the whole test suite through ctest. FDB_SANITIZE=1 builds with
# AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# sanitizer builds compile at -O1 with line tables only: half the compile time of -O2 -g (44 s
# against 22 s for tests/nn/nn_test.cc on the AMD Zen 5 machine), reports still name lines
asan_flags="-O1 -g1 -DNDEBUG"
if [ "${FDB_SANITIZE:-0}" = "1" ]; then
  dir=build-asan
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$asan_flags" \
    -DFDB_SANITIZE=ON -DFDB_BUILD_BENCHMARKS=OFF
else
  dir=build
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFDB_BUILD_TESTS=ON -DFDB_BUILD_BENCHMARKS=ON
fi
cmake --build "$dir" -j"$(nproc)"
# tests without a timeout of their own: ctest's 1500 s, ten times that under the sanitizers
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" --timeout "$([ "$dir" = build-asan ] && echo 15000 || echo 1500)"
# the fast modules once more under AddressSanitizer + UndefinedBehaviorSanitizer, every time
# (issue 21): their test binaries run straight from build-asan/ (FDB_ASAN_MODULES=0 skips this;
# FDB_SANITIZE=1 above runs the whole suite that way instead)
if [ "$dir" = build ] && [ "${FDB_ASAN_MODULES:-1}" = "1" ]; then
  modules="nn detector replay baselines core"  # the longest first: xargs starts them in this order
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$asan_flags" -DFDB_SANITIZE=ON -DFDB_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build build-asan -j"$(nproc)" --target $(for m in $modules; do printf '%s_test ' "$m"; done)
  # the binaries run side by side, nproc at a time, each one's output kept together; the step
  # fails if any of them does. Left out here, not in the normal build or under FDB_SANITIZE=1: the
  # two flow-head training runs (FlowHeadTest.Trained*, .TokensFit*; 74 of the step's 184 s on the
  # AMD Zen 5 machine), thousands of steps through the kernels that nn_test's gradient and GEMM
  # tests already take through every shape
  mkdir -p build-asan/logs
  export GTEST_FILTER="-FlowHeadTest.TrainedFlowReproducesATwoComponentMixture:FlowHeadTest.TokensFitAChunkWiderThanTheNetworkWhereTheMlpCannot"
  printf '%s\n' $modules | FDB_ASSETS="$PWD/assets" xargs -P "$(nproc)" -I{} sh -c \
    'build-asan/tests/{}/{}_test --gtest_brief=1 > build-asan/logs/{}.log 2>&1; rc=$?; echo "sanitizer build: {}_test (exit $rc)"; cat build-asan/logs/{}.log; exit $rc'
fi
# an outside project builds against the installed package (issue 4), when that part exists
if [ -x scripts/ci-example.sh ] && [ "$dir" = build ]; then
  bash scripts/ci-example.sh "$dir"
fi
