#!/usr/bin/env bash
# An interrupted `georient apply` must leave a previous output intact:
#   interrupt.sh GEORIENT TRANSFORM BIG_CLOUD WORKDIR SIGNAL [--require-cleanup]
# Starts apply writing over an existing output, waits until its atomic-write temporary
# (.NAME.tmp-*) is being filled, sends SIGNAL (KILL, TERM, INT) and checks that the old output
# is byte-identical and that no other (complete or partial) output file appeared under the
# output's name. A stray temporary is allowed after SIGKILL (no process can clean up after it);
# with --require-cleanup (TERM, INT) none may remain.
set -u
ulimit -c 0  # SIGQUIT dumps core by default: no core file in the test directory
georient=$1 transform=$2 cloud=$3 work=$4 sig=$5 require_cleanup=${6:-}
set -m  # background jobs in their own process group, SIGINT not ignored (bash ignores it otherwise)
dir="$work/interrupt_$sig"
rm -rf "$dir"
mkdir -p "$dir"
out="$dir/out.ply"
printf 'previous output of an earlier run\n' >"$out"
cp "$out" "$dir/reference"

"$georient" apply "$transform" "$cloud" "$out" >"$dir/stdout" 2>"$dir/stderr" &
pid=$!
# Wait (at most 20 s) until the temporary exists and has some content: mid-write.
started=0
for _ in $(seq 1 2000); do
  tmpf=$(find "$dir" -maxdepth 1 -name '.out.ply.tmp-*' -size +0 2>/dev/null | head -n 1)
  if [ -n "$tmpf" ]; then started=1; break; fi
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
if [ $started -eq 0 ]; then
  wait "$pid"
  echo "FAIL: apply finished (exit $?) before it could be interrupted; stderr:"
  cat "$dir/stderr"
  exit 1
fi
kill -s "$sig" "$pid"
wait "$pid"
rc=$?
echo "apply interrupted by SIG$sig mid-write: exit status $rc"
fail=0
if ! cmp -s "$dir/reference" "$out"; then
  echo "FAIL: the previous output was changed"
  fail=1
fi
others=$(find "$dir" -maxdepth 1 -type f ! -name reference ! -name stdout ! -name stderr \
  ! -name out.ply ! -name '.out.ply.tmp-*')
if [ -n "$others" ]; then
  echo "FAIL: unexpected files: $others"
  fail=1
fi
stray=$(find "$dir" -maxdepth 1 -name '.out.ply.tmp-*')
if [ -n "$stray" ]; then
  echo "stray temporary left: $(basename "$stray") ($(stat -c %s "$stray") bytes)"
  if [ "$require_cleanup" = --require-cleanup ]; then
    echo "FAIL: after SIG$sig the program should remove its temporary (remove_pending_temporaries)"
    fail=1
  fi
fi
if [ "$rc" -eq 0 ]; then
  echo "FAIL: apply reported success although it was interrupted"
  fail=1
fi
exit $fail
