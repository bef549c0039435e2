#!/usr/bin/env bash
# The README's test command: install the dependencies, build everything (Release, tests and
# benchmarks) and run the whole test suite through ctest. FDB_SANITIZE=1 builds with
# AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if [ "${FDB_SANITIZE:-0}" = "1" ]; then
  dir=build-asan
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFDB_SANITIZE=ON -DFDB_BUILD_BENCHMARKS=OFF
else
  dir=build
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFDB_BUILD_TESTS=ON -DFDB_BUILD_BENCHMARKS=ON
fi
cmake --build "$dir" -j"$(nproc)"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)"
# the fast modules once more under AddressSanitizer + UndefinedBehaviorSanitizer, every time
# (issue 21): their test binaries run straight from build-asan/ (FDB_ASAN_MODULES=0 skips this;
# FDB_SANITIZE=1 above runs the whole suite that way instead)
if [ "$dir" = build ] && [ "${FDB_ASAN_MODULES:-1}" = "1" ]; then
  modules="core nn detector baselines replay"
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFDB_SANITIZE=ON \
    -DFDB_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build build-asan -j"$(nproc)" --target $(for m in $modules; do printf '%s_test ' "$m"; done)
  for m in $modules; do
    echo "sanitizer build: ${m}_test"
    FDB_ASSETS="$PWD/assets" "build-asan/tests/$m/${m}_test" --gtest_brief=1
  done
fi
# an outside project builds against the installed package (issue 4), when that part exists
if [ -x scripts/ci-example.sh ] && [ "$dir" = build ]; then
  bash scripts/ci-example.sh "$dir"
fi
