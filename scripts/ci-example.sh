#!/usr/bin/env bash
# Installs fdbench from a build dir into a temporary prefix, builds examples/monitor against
# the installed package as a separate CMake project, and runs it.
# Usage: scripts/ci-example.sh <build-dir>
set -euo pipefail
build=${1:?usage: scripts/ci-example.sh <build-dir>}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --build "$build" --target fdb_detector
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
cmake -S "$root/examples/monitor" -B "$tmp/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > /dev/null
cmake --build "$tmp/example"
(cd "$tmp" && "$tmp/example/monitor_example")
