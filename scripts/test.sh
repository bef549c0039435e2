#!/usr/bin/env bash
# The README's test command: install the dependencies, build everything (Release, tests and
# benchmarks) and run the whole test suite through ctest. FDB_SANITIZE=1 builds with
# AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# sanitizer builds compile at -Og with line tables only: a third less compile time than -O1
# (44.1 against 29.1 s for nn/heads.cc under ASan on the AMD Zen 5 machine; -O1 was itself half
# of -O2 -g), reports still name lines; the CI step's five module binaries then run in 69 s
# (nn_test in two shards; 50 s at -O1), the sanitizer build in 267 s instead of about 370 s
asan_flags="-Og -g1 -DNDEBUG"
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
  modules="nn detector replay baselines core"
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$asan_flags" -DFDB_SANITIZE=ON -DFDB_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build build-asan -j"$(nproc)" --target $(for m in $modules; do printf '%s_test ' "$m"; done)
  # the binaries run side by side, nproc at a time, each one's output kept together; the step
  # fails if any of them does. Left out here, not in the normal build or under FDB_SANITIZE=1: the
  # two flow-head training runs (FlowHeadTest.Trained*, .TokensFit*; 74 of the step's 184 s at -O1
  # on the AMD Zen 5 machine), thousands of steps through the kernels that nn_test's gradient and GEMM
  # tests already take through every shape
  mkdir -p build-asan/logs
  export GTEST_FILTER="-FlowHeadTest.TrainedFlowReproducesATwoComponentMixture:FlowHeadTest.TokensFitAChunkWiderThanTheNetworkWhereTheMlpCannot"
  # nn_test, the longest, runs as two gtest shards; the items start longest first ($modules'
  # order)
  for m in $modules; do if [ "$m" = nn ]; then printf '%s\n' nn:0 nn:1; else printf '%s\n' "$m"; fi; done | FDB_ASSETS="$PWD/assets" xargs -P "$(nproc)" -I{} sh -c \
    'm=${1%:*}; s=${1#*:}; [ "$s" = "$1" ] && s=""; log=build-asan/logs/$m${s:+_$s}.log
     if [ -n "$s" ]; then export GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$s; fi
     build-asan/tests/$m/${m}_test --gtest_brief=1 > "$log" 2>&1; rc=$?
     echo "sanitizer build: ${m}_test${s:+ (shard $s of 2)} (exit $rc)"; cat "$log"; exit $rc' _ {}
fi
# an outside project builds against the installed package (issue 4), when that part exists
if [ -x scripts/ci-example.sh ] && [ "$dir" = build ]; then
  bash scripts/ci-example.sh "$dir"
fi
