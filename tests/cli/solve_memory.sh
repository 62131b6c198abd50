#!/usr/bin/env bash
# solve_memory.sh BIN WORKDIR LIMIT_KB [OPTION...]: `georient solve [OPTION...]` on 250 000
# generated points (local -> local, no certificate: above SolveRequest::certify_max_points) under
# `ulimit -v LIMIT_KB`.
# The regression guard of issue 13 item 7 (memory, not time): see solve_memory.cmake for the bound.
set -u
bin=$1 work=$2 limit=$3
shift 3
mkdir -p "$work"
m=$work/memory_model.csv c=$work/memory_control.csv out=$work/memory_report.txt
awk -v m="$m" -v c="$c" 'BEGIN {
  print "id,x,y,z" > m; print "id,x,y,z" > c
  for (i = 0; i < 250000; i++) {
    x = (i % 500) * 2.0; y = int(i / 500) * 2.0; z = 10 * sin(x / 90.0)
    printf "P%d,%.3f,%.3f,%.3f\n", i, x, y, z > m
    printf "P%d,%.4f,%.4f,%.4f\n", i, 0.955336 * x - 0.295520 * y + 1000 + 0.003 * sin(i),
      0.295520 * x + 0.955336 * y + 2000 + 0.003 * cos(i * 1.3), z + 30 + 0.004 * sin(i * 2.1) > c
  } }'
(ulimit -v "$limit" && exec "$bin" solve "$m" "$c" "$@") > "$out" 2> "$out.err"
rc=$?
status=0
if [ "$rc" -ne 0 ]; then
  echo "solve_memory: exit $rc under ulimit -v $limit (kB):"; cat "$out.err"; status=1
elif ! grep -q '^  points   250000 control, 0 check$' "$out"; then
  echo "solve_memory: the report does not fit 250000 points:"; head -20 "$out"; status=1
elif ! grep -q '^  status   ok' "$out"; then
  echo "solve_memory: no usable solution:"; head -20 "$out"; status=1
fi
rm -f "$m" "$c" "$out" "$out.err"
[ "$status" -eq 0 ] && echo "solve_memory: 250000 points solved within $limit kB of address space ($*)"
exit "$status"
