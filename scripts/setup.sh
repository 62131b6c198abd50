#!/usr/bin/env bash
# One command from a fresh Debian machine to a working georient:
#   scripts/setup.sh sample          install what is missing, build, run the sample georeferencing job
#   scripts/setup.sh test            install what is missing, build, run every test with CTest, then
#                                    the whole suite again under ASan+UBSan (scripts/sanitize.sh) and
#                                    a short libFuzzer run of each harness (scripts/fuzz.sh)
#   scripts/setup.sh test --quick    the normal build and its tests only (also GEORIENT_CI_QUICK=1)
# Build directories: build/ (override with GEORIENT_BUILD_DIR); the sanitized tree, which also
# holds the libFuzzer harnesses, is build-asan/ (GEORIENT_ASAN_BUILD_DIR). Parallelism: all cores
# (GEORIENT_JOBS). Fuzz time per harness: GEORIENT_FUZZ_SECONDS (default 30). Generator: Ninja.
set -euo pipefail

mode=${1:-}
quick=${GEORIENT_CI_QUICK:-0}
case "$mode" in
  sample|test) ;;
  *) echo "usage: scripts/setup.sh sample|test [--quick]" >&2; exit 2 ;;
esac
if [ "${2:-}" = --quick ]; then
  quick=1
elif [ $# -gt 1 ]; then
  echo "usage: scripts/setup.sh sample|test [--quick]" >&2; exit 2
fi

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_BUILD_DIR:-$root/build}
jobs=${GEORIENT_JOBS:-$(nproc 2>/dev/null || echo 2)}
export GEORIENT_JOBS=$jobs

if [ "$mode" = test ] && [ "$quick" != 1 ]; then
  "$root/scripts/install-deps.sh" --sanitizers
else
  "$root/scripts/install-deps.sh"
fi
# Ninja for a new build tree (an existing tree keeps the generator it was made with).
if [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja >/dev/null; then export CMAKE_GENERATOR=Ninja; fi

t0=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
t1=$(date +%s)

if [ "$mode" = sample ]; then
  exec "$root/scripts/run-sample.sh" "$build/apps/georient"
fi

ctest --test-dir "$build" --output-on-failure -j "$jobs"
t2=$(date +%s)
echo "setup.sh: normal build $((t1 - t0)) s, tests $((t2 - t1)) s"
if [ "$quick" = 1 ]; then
  echo "setup.sh: --quick: sanitizer and fuzz runs skipped"
  exit 0
fi

# The whole suite under ASan+UBSan (clang), in a tree that also builds the libFuzzer harnesses...
asan=${GEORIENT_ASAN_BUILD_DIR:-$root/build-asan}
GEORIENT_ASAN_BUILD_DIR=$asan GEORIENT_SANITIZE_FUZZERS=1 "$root/scripts/sanitize.sh"
t3=$(date +%s)
# ...which then run from there, GEORIENT_JOBS at a time; any crash, leak, hang or report fails.
GEORIENT_FUZZ_BUILD_DIR=$asan "$root/scripts/fuzz.sh" "${GEORIENT_FUZZ_SECONDS:-30}"
t4=$(date +%s)
echo "setup.sh: normal build $((t1 - t0)) s, tests $((t2 - t1)) s;" \
  "sanitized build + tests $((t3 - t2)) s; fuzz $((t4 - t3)) s; total $((t4 - t0)) s"
