#!/usr/bin/env bash
# Fault injection for the output writers (issue 13), in a PRIVATE mount namespace so that no real
# file system or device node is touched:
#   faults.sh CASE GEORIENT DATADIR
# Re-executes itself under `unshare -m` (needs root or user namespaces), mounts a small tmpfs on a
# private directory and, for the device cases, makes its own device nodes there with mknod. Exits
# 77 (CTest SKIP_RETURN_CODE) with a message when it cannot. Cases:
#   enospc    a full disk while solve writes four outputs: all old files stay, no temporary
#   dev_null  --json on a null device node: written directly, the node stays a device
#   dev_full  --json on a "full" device node (ENOSPC on write): exit 1, the other outputs of the
#             run keep their old contents
set -u
case_name=$1 georient=$2 data=$3
if [ "${GEORIENT_FAULTS_INNER:-}" != 1 ]; then
  if ! command -v unshare >/dev/null; then echo "SKIP: no unshare(1)"; exit 77; fi
  if ! unshare -m --propagation private true 2>/dev/null; then
    echo "SKIP: cannot create a private mount namespace (needs root or user namespaces)"
    exit 77
  fi
  GEORIENT_FAULTS_INNER=1 exec unshare -m --propagation private bash "$0" "$@"
fi
mnt=$(mktemp -d "${TMPDIR:-/tmp}/georient-faults.XXXXXX")
trap 'cd / && umount "$mnt" 2>/dev/null; rmdir "$mnt"' EXIT
size=256k
[ "$case_name" = enospc ] && size=64k
if ! mount -t tmpfs -o size=$size,mode=0755 georient-faults "$mnt"; then
  echo "SKIP: cannot mount a tmpfs in the private namespace"
  exit 77
fi
fail=0
complain() { echo "FAIL: $*"; fail=1; }
cp "$data/model.csv" "$data/control_geodetic.csv" "$mnt/"
cd "$mnt" || exit 1
solve=("$georient" solve model.csv control_geodetic.csv --control-frame geodetic --quiet)
set_old() { for f in "$@"; do printf 'old %s\n' "$f" >"$f"; done; }
check_old() { for f in "$@"; do grep -qx "old $f" "$f" || complain "$f was changed"; done; }
no_temporaries() {
  local t
  t=$(find . -name '.*.tmp-*')
  [ -z "$t" ] || complain "stray temporaries: $t"
}

case "$case_name" in
enospc)
  # ~65 KB of new outputs (HTML 30 KB, JSON 15 KB, SVG 15 KB, GeoJSON 6 KB) on a 64 KiB tmpfs
  # that already holds the inputs and the old outputs: some temporaries fit, not all.
  outs=(r.html r.json r.svg r.geojson t.json)
  set_old "${outs[@]}"
  df -k . | tail -n 1
  "${solve[@]}" --report r.html --json r.json --plot r.svg --geojson r.geojson \
    --transform-out t.json >out.txt 2>err.txt
  rc=$?
  [ $rc -eq 1 ] || complain "exit $rc, expected 1"
  grep -q 'No space left on device' err.txt || complain "stderr: $(cat err.txt)"
  check_old "${outs[@]}"
  no_temporaries
  ;;
dev_null | dev_full)
  if [ "$case_name" = dev_null ]; then minor=3; else minor=7; fi
  if ! mknod dev c 1 $minor 2>/dev/null; then
    echo "SKIP: cannot make a device node on the private tmpfs (mknod)"
    exit 77
  fi
  set_old r.geojson t.json
  "${solve[@]}" --json dev --geojson r.geojson --transform-out t.json >out.txt 2>err.txt
  rc=$?
  [ -c dev ] || complain "the device node was replaced: $(ls -l dev)"
  if [ $minor -eq 3 ]; then
    [ $rc -eq 0 ] || complain "exit $rc, expected 0: $(cat err.txt)"
    grep -q '"georient_transform"' t.json || complain "t.json not written"
  else
    [ $rc -eq 1 ] || complain "exit $rc, expected 1"
    grep -q 'cannot write "dev": No space left on device' err.txt || complain "stderr: $(cat err.txt)"
    check_old r.geojson t.json  # the device failed before any rename
  fi
  no_temporaries
  ;;
*)
  echo "faults.sh: unknown case '$case_name'" >&2
  exit 2
  ;;
esac
[ $fail -eq 0 ] && echo "PASS: $case_name"
exit $fail
