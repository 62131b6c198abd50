#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang and runs each for a while (docs/HARDENING.md):
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     default 60 s each, all harnesses
#   scripts/fuzz.sh 3600                                   the longer local run
#   scripts/fuzz.sh 300 point_cloud
# Harnesses: coordinate_file transform_file point_cloud. Build directory: build-fuzz/ (override
# with GEORIENT_FUZZ_BUILD_DIR); the library is compiled with
# -fsanitize=fuzzer-no-link,address,undefined, the harnesses with -fsanitize=fuzzer.
# Each run starts from the committed seeds fuzz/corpus/<name>/ and grows a working corpus in
# build-fuzz/corpus/<name>/ (not committed; kept between runs). A crash, leak, timeout (> 10 s
# for one input), out-of-memory (> 2 GB) or sanitizer report stops that harness and leaves the
# reproducer in build-fuzz/artifacts/<name>/; the script then exits 1. Commit a reproducer, once
# fixed, under fuzz/corpus/<name>/ so the replay test (ctest -L fuzz) keeps it as a regression seed.
# A build directory that is already configured with GEORIENT_BUILD_FUZZERS=ON is used as it is
# (not reconfigured): scripts/setup.sh test builds the harnesses inside its sanitized test tree
# (scripts/sanitize.sh with GEORIENT_SANITIZE_FUZZERS=1) and runs them from there.
# Harnesses run GEORIENT_JOBS at a time (default: all cores), each in its own process.
# Needs clang++ and libFuzzer (Debian: clang, libclang-rt-14-dev).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${GEORIENT_JOBS:-$(nproc 2>/dev/null || echo 2)}
seconds=${1:-60}
[ $# -gt 0 ] && shift
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(coordinate_file transform_file point_cloud)
cxx=${CXX_FUZZ:-clang++}

if ! grep -qx 'GEORIENT_BUILD_FUZZERS:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  if [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja >/dev/null; then export CMAKE_GENERATOR=Ninja; fi
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
    -DGEORIENT_SANITIZE=fuzzer-no-link,address,undefined -DGEORIENT_BUILD_FUZZERS=ON \
    -DGEORIENT_BUILD_TESTS=OFF -DGEORIENT_BUILD_APPS=OFF -DGEORIENT_BUILD_BENCHMARKS=OFF >/dev/null
fi
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

# The point_cloud harness writes its temporary files under $TMPDIR: keep them in the build tree
# (a worker killed by libFuzzer cannot clean up after itself).
export TMPDIR=$build/tmp
mkdir -p "$TMPDIR"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}
# One harness: run it, then report. Output of each harness goes to its own log.
run_one() {
  local h=$1 corpus=$build/corpus/$1 artifacts=$build/artifacts/$1/ rc=0 before found
  mkdir -p "$corpus" "$artifacts"
  before=$(find "$artifacts" -type f | wc -l)
  # -fork=1 with -ignore_*: one worker process, restarted after a crash, so a run collects every
  # distinct crash instead of stopping at the first one.
  "$build/fuzz/fuzz_$h" "$corpus" "$root/fuzz/corpus/$h" -max_total_time="$seconds" \
    -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$artifacts" >"$build/fuzz_$h.log" 2>&1 || rc=$?
  found=$(( $(find "$artifacts" -type f | wc -l) - before ))
  {
    echo "fuzz.sh: $h: $(grep -E '^#[0-9]+: cov: ' "$build/fuzz_$h.log" | tail -n 1 || true)"
    if [ $rc -ne 0 ] || [ $found -gt 0 ]; then
      echo "fuzz.sh: $h: $found new reproducer(s) in $artifacts (exit $rc); reports in $build/fuzz_$h.log"
      grep -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|invariant violated|SUMMARY' \
        "$build/fuzz_$h.log" | sort | uniq -c | sort -rn | head -n 20 || true
    else
      echo "fuzz.sh: $h: no crash in $seconds s"
    fi
  } >"$build/fuzz_$h.summary"
  [ $rc -eq 0 ] && [ $found -eq 0 ]
}

status=0
pids=()
names=()
for h in "${harnesses[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  echo "fuzz.sh: $h for $seconds s"
  run_one "$h" &
  pids+=($!)
  names+=("$h")
done
for i in "${!pids[@]}"; do
  if ! wait "${pids[$i]}"; then status=1; cat "$build/fuzz_${names[$i]}.summary" >&2
  else cat "$build/fuzz_${names[$i]}.summary"; fi
done
exit $status
