#!/usr/bin/env bash
# One command from a fresh Debian machine to a working georient:
#   scripts/setup.sh sample   install what is missing, build, run the sample georeferencing job
#   scripts/setup.sh test     install what is missing, build, run every test with CTest
# Build directory: build/ (override with GEORIENT_BUILD_DIR). Parallelism: all cores.
set -euo pipefail

mode=${1:-}
case "$mode" in
  sample|test) ;;
  *) echo "usage: scripts/setup.sh sample|test" >&2; exit 2 ;;
esac

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_BUILD_DIR:-$root/build}
jobs=$(nproc 2>/dev/null || echo 2)

"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

if [ "$mode" = sample ]; then
  exec "$root/scripts/run-sample.sh" "$build/apps/georient"
else
  ctest --test-dir "$build" --output-on-failure -j "$jobs"
fi
