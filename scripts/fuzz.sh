#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; tests/fuzz) in build-fuzz/ and runs each
# for RUNS executions (default 1,000,000) or MAX_SECONDS (default 1200), whichever comes first,
# from a copy of its committed seed corpus. New crashes land in build-fuzz/crashes/<target>/;
# the summary line of each target (executions, exec/s, coverage) goes to
# build-fuzz/summary/<target>.txt. Two invocations with different targets may run at once.
#   bash scripts/fuzz.sh [target ...]      (default: every target)
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-1000000}
MAX_SECONDS=${MAX_SECONDS:-1200}
packages=(clang libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=(); [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
bash scripts/install-deps.sh
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFDB_FUZZ=ON \
  -DFDB_BUILD_TESTS=OFF -DFDB_BUILD_BENCHMARKS=OFF -DFDB_BUILD_PYTHON=OFF > build-fuzz-configure.log 2>&1 && mv build-fuzz-configure.log build-fuzz/configure.log
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(npy manifest init-states detector hns-checkpoint policy-file score-csv score-export table-json cli)
fi
ninja -C build-fuzz $(for t in "${targets[@]}"; do echo "fuzz_${t//-/_}"; done)
export FDB_ASSETS="$PWD/assets"
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
mkdir -p build-fuzz/summary
for t in "${targets[@]}"; do
  summary=build-fuzz/summary/$t.txt
  n=${t//-/_}
  work=build-fuzz/corpus/$t
  mkdir -p "$work" "build-fuzz/crashes/$t"
  cp -n tests/fuzz/corpus/$t/* "$work"/ 2>/dev/null || true
  dict=()
  [ -f "tests/fuzz/dict/$t.dict" ] && dict=(-dict="tests/fuzz/dict/$t.dict")
  log=build-fuzz/fuzz-$t.log
  set +e
  ./build-fuzz/tests/fuzz/fuzz_$n "$work" "${dict[@]}" -runs="$RUNS" -max_total_time="$MAX_SECONDS" -timeout=1 \
    -rss_limit_mb=2048 -artifact_prefix="build-fuzz/crashes/$t/" -print_final_stats=1 > "$log" 2>&1
  rc=$?
  set -e
  done_line=$(grep -E "^#[0-9]+.*DONE|^#[0-9]+" "$log" | tail -1)
  execs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
  rate=$(grep -E "stat::average_exec_per_sec" "$log" | awk '{print $2}')
  cov=$(echo "$done_line" | grep -oE "cov: [0-9]+" | awk '{print $2}')
  ft=$(echo "$done_line" | grep -oE "ft: [0-9]+" | awk '{print $2}')
  echo "$t rc=$rc executions=${execs:-?} exec/s=${rate:-?} cov=${cov:-?} ft=${ft:-?}" | tee "$summary"
done
