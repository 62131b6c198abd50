#!/usr/bin/env bash
# Scenarios of issue 13 ("writing outputs") that need more than one command:
#   outputs.sh CASE GEORIENT WORKDIR DATADIR
# DATADIR holds model.csv and control.csv (tests/cli/good). Each case prints what it checks and
# exits 0 (pass) or 1 (fail, with the reason).
set -u
case_name=$1 georient=$2 work=$3 data=$4
dir="$work/outputs_$case_name"
rm -rf "$dir"
mkdir -p "$dir"
cd "$dir" || exit 1
cp "$data/model.csv" "$data/control.csv" .
fail=0
complain() { echo "FAIL: $*"; fail=1; }
no_temporaries() {  # no atomic-write temporary anywhere under $1
  local t
  t=$(find "$1" -name '.*.tmp-*' 2>/dev/null)
  [ -z "$t" ] || complain "stray temporaries: $t"
}
# A manifest of N jobs on the same two files, one output folder per job.
manifest() {
  echo "id,model,control" >"$2"
  for i in $(seq 1 "$1"); do echo "j$i,model.csv,control.csv"; done >>"$2"
}

case "$case_name" in
fifo)  # item 9: a FIFO is written in place, not replaced by a regular file
  mkfifo report.fifo
  cat report.fifo >received.json &
  reader=$!
  "$georient" solve model.csv control.csv --json report.fifo --quiet || complain "solve failed"
  [ -p report.fifo ] || kill "$reader" 2>/dev/null  # replaced: the reader would wait forever
  wait "$reader"
  [ -p report.fifo ] || complain "report.fifo is no longer a FIFO"
  grep -q '"georient_report": 2' received.json || complain "the reader did not get the report"
  ;;
dash)  # item 9: '-' is standard output, and then no text report is mixed into it
  "$georient" solve model.csv control.csv --json - --transform-out t.json >stdout.txt ||
    complain "solve --json - failed"
  head -c 1 stdout.txt | grep -q '{' || complain "standard output does not start with the JSON"
  grep -q '"georient_report": 2' stdout.txt || complain "no JSON report on standard output"
  if grep -q 'status ' stdout.txt; then complain "the text report was mixed into the JSON"; fi
  grep -q '"georient_transform": 1' t.json || complain "t.json not written"
  # /dev/stdout is the same descriptor: appended at its position, the redirected file stays.
  printf 'before\n' >dev.txt
  "$georient" solve model.csv control.csv --transform-out /dev/stdout >>dev.txt ||
    complain "--transform-out /dev/stdout failed"
  head -n 1 dev.txt | grep -qx before || complain "/dev/stdout truncated the redirected file"
  grep -q '"georient_transform": 1' dev.txt || complain "no transform on /dev/stdout"
  # A reader already gone: the write to '-' fails (SIGPIPE) before any rename, so the file
  # output of the same run is not replaced either, and no temporary remains.
  printf 'old\n' >t2.json
  (sleep 0.3; exec "$georient" solve model.csv control.csv --json - --transform-out t2.json) | true
  rc=${PIPESTATUS[0]}
  [ "$rc" -eq 141 ] || complain "closed pipe: exit $rc, expected 141 (SIGPIPE)"
  grep -qx old t2.json || complain "t2.json was replaced although the '-' output failed"
  no_temporaries .
  ;;
mode)  # item 14: a 0600 report stays 0600 (and keeps its owner when root replaces it)
  printf 'old\n' >secret.json
  chmod 600 secret.json
  if [ "$(id -u)" = 0 ]; then chown 4321:4322 secret.json; fi
  "$georient" solve model.csv control.csv --json secret.json --quiet || complain "solve failed"
  [ "$(stat -c %a secret.json)" = 600 ] || complain "mode is $(stat -c %a secret.json), not 600"
  if [ "$(id -u)" = 0 ]; then
    [ "$(stat -c %u:%g secret.json)" = 4321:4322 ] ||
      complain "owner is $(stat -c %u:%g secret.json), not 4321:4322"
  fi
  grep -q '"georient_report": 2' secret.json || complain "not replaced"
  ;;
symlink)  # item 14: a symlinked output stays a link; its target (elsewhere) is replaced
  mkdir real links
  printf 'old\n' >real/t.json
  ln -s ../real/t.json links/t.json
  ln -s ../real/new.json links/new.json  # dangling: the target is created
  "$georient" solve model.csv control.csv --transform-out links/t.json --json links/new.json \
    --quiet || complain "solve failed"
  [ -L links/t.json ] || complain "links/t.json was replaced by a regular file"
  [ -L links/new.json ] || complain "links/new.json was replaced by a regular file"
  grep -q '"georient_transform": 1' real/t.json || complain "real/t.json not written"
  grep -q '"georient_report": 2' real/new.json || complain "real/new.json not written"
  no_temporaries .
  ;;
long_name)  # item 14: a 245-character name (valid) gets a temporary within NAME_MAX
  name=$(printf 'r%.0s' $(seq 1 240)).json
  "$georient" solve model.csv control.csv --json "$name" --quiet || complain "solve failed"
  grep -q '"georient_report": 2' "$name" || complain "the 245-character output was not written"
  name=$(printf 'r%.0s' $(seq 1 250)).json  # 255, the longest valid name
  "$georient" solve model.csv control.csv --json "$name" --quiet || complain "255 failed"
  no_temporaries .
  ;;
transform_fifo)  # item 15: a transform "file" that never ends is read only up to the limit
  mkfifo endless.json
  (yes '          ' >endless.json 2>/dev/null &)
  out=$(timeout 20 "$georient" apply endless.json model.csv out.csv 2>&1)
  rc=$?
  [ $rc -eq 1 ] || complain "exit $rc, expected 1"
  echo "$out" | grep -q 'endless.json: larger than 1048576 bytes (1 MiB), the limit' ||
    complain "message: $out"
  [ ! -e out.csv ] || complain "out.csv was written"
  ;;
batch_sigpipe)  # item 12: `batch 2>&1 | head -n 1` still writes the complete summaries
  manifest 200 m.csv
  "$georient" batch m.csv -j 2 2>&1 | head -n 1 >first_line.txt
  rc=${PIPESTATUS[0]}
  [ "$rc" -eq 0 ] || complain "batch exit $rc after its reader went away, expected 0"
  [ "$(wc -l <m-summary.csv)" -eq 201 ] || complain "summary has $(wc -l <m-summary.csv) lines, expected 201"
  grep -q '"jobs": 200' m-summary.json || complain "JSON summary incomplete"
  no_temporaries .
  ;;
batch_lock)  # item 13: a second run into the same reports is refused while the first runs
  manifest 150 m.csv
  "$georient" batch m.csv -j 1 --quiet >first.out 2>first.err &
  first=$!
  for _ in $(seq 1 500); do [ -e out/j150/.georient-batch.lock ] && break; sleep 0.01; done
  "$georient" batch m.csv --quiet >second.out 2>second.err
  rc=$?
  kill -0 "$first" 2>/dev/null || echo "note: the first run had already finished"
  wait "$first" || complain "the first run failed: $(cat first.err)"
  [ $rc -eq 2 ] || complain "second run: exit $rc, expected 2; $(cat second.err)"
  grep -q 'being written by another georient batch run (PID [0-9]*)' second.err ||
    complain "message: $(cat second.err)"
  [ "$(wc -l <m-summary.csv)" -eq 151 ] || complain "the first run's summary is incomplete"
  # Shards of one manifest into ONE shared folder do not conflict (different reports).
  { echo "id,model,control,output"; for i in $(seq 1 40); do echo "s$i,model.csv,control.csv,shared"; done; } >s.csv
  "$georient" batch s.csv --shard 1/2 --quiet >/dev/null 2>s1.err &
  s1=$!
  "$georient" batch s.csv --shard 2/2 --quiet >/dev/null 2>s2.err
  rc2=$?
  wait "$s1"
  rc1=$?
  [ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] || complain "shards: exit $rc1/$rc2: $(cat s1.err s2.err)"
  [ "$(ls shared/*.report.json | wc -l)" -eq 40 ] || complain "shards: not all 40 reports"
  ;;
resume_stale)  # item 12: --resume removes the temporaries of a killed run (dead PID only)
  manifest 3 m.csv
  "$georient" batch m.csv --quiet >/dev/null 2>&1 || complain "first run failed"
  sh -c 'exit 0' &
  dead=$!
  wait "$dead"
  stale_report="out/j2/.j2.report.json.tmp-$dead-0123456789abcdef"
  stale_summary=".m-summary.csv.tmp-$dead-00000000000000ff"
  live="out/j3/.j3.report.txt.tmp-$$-0123456789abcdef"  # this shell is alive: kept
  head -c 100000 /dev/zero >"$stale_report"
  head -c 100000 /dev/zero >"$stale_summary"
  : >"$live"
  "$georient" batch m.csv --resume --quiet >/dev/null 2>resume.err || complain "resume failed"
  [ ! -e "$stale_report" ] || complain "$stale_report remains"
  [ ! -e "$stale_summary" ] || complain "$stale_summary remains"
  [ -e "$live" ] || complain "the temporary of a live process was removed"
  ;;
interrupt_set)  # item 11: SIGTERM at any time leaves the four outputs all old or all new
  awk 'BEGIN { print "id,x,y,z"; for (i = 0; i < 6000; i++)
         printf "P%d,%.4f,%.4f,%.4f\n", i, (i * 37) % 1000 / 10, (i * 91) % 997 / 10, (i % 89) / 10 }' >big_m.csv
  awk -F, 'NR == 1 { print; next } { printf "%s,%.4f,%.4f,%.4f\n", $1, 2 * $2 + 1000, 2 * $3 + 2000, 2 * $4 + 10 }' big_m.csv >big_c.csv
  outs="r.json r.svg r.html t.json"
  start=$(date +%s%N)
  "$georient" solve big_m.csv big_c.csv --json r.json --plot r.svg --report r.html \
    --transform-out t.json --quiet || complain "calibration run failed"
  ms=$((($(date +%s%N) - start) / 1000000))
  echo "one run: $ms ms"
  mixed=0 old=0 new=0
  for k in $(seq 1 10); do
    for f in $outs; do printf 'old %s\n' "$f" >"$f"; done
    "$georient" solve big_m.csv big_c.csv --json r.json --plot r.svg --report r.html \
      --transform-out t.json --quiet &
    pid=$!
    # Kill between 40 % and 100 % of a run: mostly in the rendering and writing phase.
    sleep "$(awk -v ms=$ms -v k=$k 'BEGIN { printf "%.3f", ms * (0.4 + 0.6 * k / 10) / 1000 }')"
    kill -TERM "$pid" 2>/dev/null
    wait "$pid"
    n_old=0
    for f in $outs; do grep -qx "old $f" "$f" && n_old=$((n_old + 1)); done
    if [ $n_old -eq 4 ]; then old=$((old + 1)); elif [ $n_old -eq 0 ]; then new=$((new + 1)); else
      mixed=$((mixed + 1)); complain "run $k: $n_old of 4 outputs old, the rest new"
    fi
    no_temporaries .
  done
  echo "10 interrupted runs: $old all old, $new all new, $mixed mixed"
  ;;
batch_interrupt_pairs)  # item 11 in batch: SIGTERM mid-batch leaves each report pair of one run
  manifest 60 m.csv
  start=$(date +%s%N)
  "$georient" batch m.csv -j 2 --quiet >/dev/null 2>&1 || complain "calibration run failed"
  ms=$((($(date +%s%N) - start) / 1000000))
  echo "one run: $ms ms"
  mixed=0 old=0 new=0
  for k in 1 2 3; do
    for i in $(seq 1 60); do
      printf 'old\n' >out/j$i/j$i.report.txt
      printf 'old\n' >out/j$i/j$i.report.json
    done
    "$georient" batch m.csv -j 2 --quiet >/dev/null 2>&1 &
    pid=$!
    sleep "$(awk -v ms=$ms -v k=$k 'BEGIN { printf "%.3f", ms * (0.1 + 0.2 * k) / 1000 }')"
    kill -TERM "$pid" 2>/dev/null
    wait "$pid"
    for i in $(seq 1 60); do
      t=new j=new
      grep -qx old out/j$i/j$i.report.txt && t=old
      grep -qx old out/j$i/j$i.report.json && j=old
      if [ $t != $j ]; then
        mixed=$((mixed + 1))
        complain "run $k: job j$i has the $t text report and the $j JSON report"
      elif [ $t = old ]; then old=$((old + 1)); else new=$((new + 1)); fi
    done
    no_temporaries .
  done
  echo "3 interrupted batches of 60 jobs: $old pairs old, $new pairs new, $mixed mixed"
  ;;
*)
  echo "outputs.sh: unknown case '$case_name'" >&2
  exit 2
  ;;
esac
[ $fail -eq 0 ] && echo "PASS: $case_name"
exit $fail
