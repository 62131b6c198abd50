#!/usr/bin/env bash
# Builds georient with AddressSanitizer + UndefinedBehaviorSanitizer and runs the whole CTest
# suite under them (docs/HARDENING.md):
#   scripts/sanitize.sh [extra ctest arguments, e.g. -L unit or -R coordinate]
# Build directory: build-asan/ (override with GEORIENT_ASAN_BUILD_DIR); RelWithDebInfo, benchmarks
# off. Parallelism: all cores (override with GEORIENT_JOBS). Sanitizer list: address,undefined
# (override with GEORIENT_SANITIZERS). Any sanitizer report aborts the test process, so the test
# fails and ctest prints the report with its stack trace.
#
# Not run here: install_consumer. It installs the (instrumented) static libraries and links an
# uninstrumented consumer and a pkg-config program against them, which cannot link without the
# sanitizer runtimes; it is a packaging test with nothing for a sanitizer to check.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_ASAN_BUILD_DIR:-$root/build-asan}
jobs=${GEORIENT_JOBS:-$(nproc 2>/dev/null || echo 2)}
sanitizers=${GEORIENT_SANITIZERS:-address,undefined}

start=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DGEORIENT_SANITIZE="$sanitizers" -DGEORIENT_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j "$jobs"
built=$(date +%s)

# detect_leaks: a leak fails the test; abort_on_error: a report ends the process with SIGABRT
# (never a silent exit code); halt_on_error + -fno-sanitize-recover=all: UB is fatal too.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}
status=0
ctest --test-dir "$build" --output-on-failure -j "$jobs" -E '^install_consumer$' "$@" || status=$?
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
exit $status
