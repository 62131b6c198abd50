#!/usr/bin/env bash
# Static analysis (docs/HARDENING.md): clang-tidy with the checked-in .clang-tidy, then cppcheck.
#   scripts/lint.sh              clang-tidy on lib/src apps tools fuzz; cppcheck on lib apps tools
#   scripts/lint.sh --all        clang-tidy also on tests/ and bench/ (slower: GoogleTest, Ceres)
#   scripts/lint.sh FILE.cpp...  clang-tidy on these files only (cppcheck skipped)
# Uses the compilation database of the build directory build/ (override with GEORIENT_BUILD_DIR),
# configuring it with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON (configure only, nothing is built).
# Exit status 1 when either tool reports anything: a clean run prints only the summary lines.
# Suppressions: clang-tidy's disabled checks are listed with reasons in .clang-tidy; cppcheck's
# in .cppcheck-suppressions; one-off cases inline (// NOLINT(check): reason, or
# // cppcheck-suppress id  reason), each with its reason.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_BUILD_DIR:-$root/build}
jobs=${GEORIENT_JOBS:-$(nproc 2>/dev/null || echo 2)}
tidy=${CLANG_TIDY:-clang-tidy}
cd "$root"

all=0
files=()
for a in "$@"; do
  case "$a" in
    --all) all=1 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) files+=("$a") ;;
  esac
done
run_cppcheck=1
if [ ${#files[@]} -gt 0 ]; then
  run_cppcheck=0
else
  mapfile -t files < <(ls lib/src/*/*.cpp apps/*.cpp tools/*.cpp fuzz/*.cpp)
  if [ $all -eq 1 ]; then
    mapfile -t -O ${#files[@]} files < <(find tests bench -name '*.cpp' | sort)
  fi
fi

# bench/ is in the compilation database only with GEORIENT_BUILD_BENCHMARKS=ON.
bench=OFF
[ $all -eq 1 ] && bench=ON
for f in "${files[@]}"; do
  case "$f" in bench/* | */bench/*) bench=ON ;; esac
done
cmake -S "$root" -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DGEORIENT_BUILD_BENCHMARKS=$bench \
  >/dev/null
status=0

start=$(date +%s)
log=$(mktemp)
db=$(mktemp -d)
trap 'rm -rf "$log" "$db"' EXIT
# In a built tree the tests' -include .../cmake_pch.hxx has g++'s cmake_pch.hxx.gch next to it,
# which clang cannot read ("not a valid precompiled PCH file"). clang-tidy gets a copy of the
# database whose -include points to copies of those headers without the .gch (same includes).
build_abs=$(cd "$build" && pwd)
while IFS= read -r h; do
  mkdir -p "$db/pch$(dirname "$h")"
  cp "$h" "$db/pch$h"
done < <(find "$build_abs" -name 'cmake_pch.hxx' -path '*/CMakeFiles/*')
sed "s|-include $build_abs/|-include $db/pch$build_abs/|g" "$build_abs/compile_commands.json" \
  >"$db/compile_commands.json"
# One clang-tidy per file, $jobs at a time; --quiet drops the "N warnings suppressed" noise.
if ! printf '%s\n' "${files[@]}" |
    xargs -P "$jobs" -I{} "$tidy" -p "$db" --quiet {} >"$log" 2>&1; then
  status=1
fi
# Keep the findings (file:line: warning/error ...) and their context; drop the per-file counters.
grep -v -E '^[0-9]+ (warning|error)s? generated\.$|^Suppressed [0-9]+ warnings' "$log" || true
n=$(grep -c -E '^[^ ].*:[0-9]+:[0-9]+: (warning|error):' "$log" || true)
# A file that does not parse has no findings but is not clean either.
failed=$(grep -c '^Error while processing' "$log" || true)
echo "lint.sh: clang-tidy: ${#files[@]} files, $n findings, $failed files not analysed," \
  "$(($(date +%s) - start)) s"

if [ $run_cppcheck -eq 1 ]; then
  start=$(date +%s)
  # lib, apps and tools only (tests are GoogleTest macros, bench Google Benchmark's); the
  # generated version.hpp lives in the build tree.
  if ! cppcheck --enable=warning,performance,portability --inline-suppr --error-exitcode=1 \
      --std=c++17 --language=c++ --quiet -j "$jobs" \
      -I lib/include -I "$build/lib/include" -I apps \
      --suppressions-list=.cppcheck-suppressions \
      --template='{file}:{line}:{column}: {severity}: {message} [{id}]' \
      lib/src apps tools; then
    status=1
  fi
  echo "lint.sh: cppcheck: lib apps tools, $(($(date +%s) - start)) s"
fi
exit $status
