#!/usr/bin/env bash
# Runs one command and checks what it did: the exact exit code, regexes on stderr/stdout, and
# what happened to output files. Used by tests/cli/CMakeLists.txt, one CTest case per call.
#
#   expect.sh [checks...] -- COMMAND [ARGS...]
#
# Checks (each may be repeated):
#   --exit N            exit code must be exactly N (required)
#   --stderr REGEX      stderr must match the extended regex (grep -E) somewhere
#   --stdout REGEX      stdout must match
#   --not-stderr REGEX  stderr must NOT match
#   --no-file PATH      PATH is removed before the run and must not exist afterwards
#   --unchanged PATH    PATH is (re)created with known content before the run and must be
#                       byte-identical afterwards (an existing output must survive a failure)
#   --keep PATH         PATH (an existing file) must be byte-identical after the run
#   --no-temp DIR       no stray atomic-write temporary (.NAME.tmp-*) may remain in DIR
#   --file-regex PATH REGEX   after the run PATH must exist and match REGEX
#   --cd DIR            run the command in DIR
# On failure it prints the command, the exit code, stdout and stderr, and exits 1.
set -u
want_exit=""
stderr_res=() stdout_res=() not_stderr_res=() no_files=() unchanged=() keep=() no_temp=() file_res=()
workdir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --exit) want_exit=$2; shift 2 ;;
    --stderr) stderr_res+=("$2"); shift 2 ;;
    --stdout) stdout_res+=("$2"); shift 2 ;;
    --not-stderr) not_stderr_res+=("$2"); shift 2 ;;
    --no-file) no_files+=("$2"); shift 2 ;;
    --unchanged) unchanged+=("$2"); shift 2 ;;
    --keep) keep+=("$2"); shift 2 ;;
    --no-temp) no_temp+=("$2"); shift 2 ;;
    --file-regex) file_res+=("$2" "$3"); shift 3 ;;
    --cd) workdir=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "expect.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
if [ -z "$want_exit" ] || [ $# -eq 0 ]; then
  echo "usage: expect.sh --exit N [checks...] -- COMMAND [ARGS...]" >&2
  exit 2
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/georient-expect.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

for f in ${no_files[@]+"${no_files[@]}"}; do rm -f -- "$f"; done
i=0
for f in ${unchanged[@]+"${unchanged[@]}"}; do
  mkdir -p -- "$(dirname -- "$f")"
  printf 'previous output, must survive: %s\n' "$f" >"$f"
  cp -- "$f" "$tmp/unchanged.$i"
  i=$((i + 1))
done

i=0
for f in ${keep[@]+"${keep[@]}"}; do
  cp -- "$f" "$tmp/keep.$i" || exit 1
  i=$((i + 1))
done

if [ -n "$workdir" ]; then cd -- "$workdir" || exit 1; fi
"$@" >"$tmp/stdout" 2>"$tmp/stderr"
got=$?

fail=0
complain() { echo "FAIL: $*"; fail=1; }
[ "$got" = "$want_exit" ] || complain "exit code $got, expected $want_exit"
for re in ${stderr_res[@]+"${stderr_res[@]}"}; do
  grep -Eq -- "$re" "$tmp/stderr" || complain "stderr does not match /$re/"
done
for re in ${stdout_res[@]+"${stdout_res[@]}"}; do
  grep -Eq -- "$re" "$tmp/stdout" || complain "stdout does not match /$re/"
done
for re in ${not_stderr_res[@]+"${not_stderr_res[@]}"}; do
  if grep -Eq -- "$re" "$tmp/stderr"; then complain "stderr matches /$re/, it must not"; fi
done
for f in ${no_files[@]+"${no_files[@]}"}; do
  [ ! -e "$f" ] || complain "output file '$f' was created"
done
i=0
for f in ${unchanged[@]+"${unchanged[@]}"}; do
  cmp -s -- "$tmp/unchanged.$i" "$f" || complain "pre-existing output '$f' was changed or removed"
  i=$((i + 1))
done
i=0
for f in ${keep[@]+"${keep[@]}"}; do
  cmp -s -- "$tmp/keep.$i" "$f" || complain "file '$f' was changed or removed"
  i=$((i + 1))
done
for d in ${no_temp[@]+"${no_temp[@]}"}; do
  stray=$(find "$d" -maxdepth 1 -name '.*.tmp-*' 2>/dev/null)
  [ -z "$stray" ] || complain "stray temporary left in '$d': $stray"
done
j=0
while [ $j -lt ${#file_res[@]} ]; do
  f=${file_res[$j]} re=${file_res[$((j + 1))]}
  if [ ! -f "$f" ]; then
    complain "expected output '$f' is missing"
  elif ! grep -Eq -- "$re" "$f"; then
    complain "'$f' does not match /$re/"
  fi
  j=$((j + 2))
done

if [ $fail -ne 0 ]; then
  echo "command: $*"
  echo "exit code: $got"
  echo "--- stdout (first 40 lines) ---"; head -n 40 "$tmp/stdout" | cut -c1-300
  echo "--- stderr (first 40 lines) ---"; head -n 40 "$tmp/stderr" | cut -c1-300
  exit 1
fi
# Echo stderr so that `ctest -V` shows the message that was checked.
head -n 5 "$tmp/stderr" | cut -c1-300
exit 0
