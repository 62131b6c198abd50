#!/usr/bin/env bash
# Every option that `georient SUBCOMMAND --help` lists must be in the man page
# docs/man/georient-SUBCOMMAND.1 (written there as \-\-name).
#   man_options.sh GEORIENT SUBCOMMAND MANPAGE
set -u
bin=$1 sub=$2 page=$3
options=$("$bin" "$sub" --help | grep -oE '^ +(-[a-zA-Z],)?--[a-z][a-z-]*' | sed -E 's/^ +(-[a-zA-Z],)?//')
[ -n "$options" ] || { echo "FAIL: no options found in '$sub --help'"; exit 1; }
fail=0
for o in $options; do
  escaped=$(printf '%s' "$o" | sed 's/-/\\\\-/g')
  if ! grep -q -- "$escaped" "$page"; then
    echo "FAIL: $o (from '$sub --help') is not in $page"
    fail=1
  fi
done
[ $fail -eq 0 ] && echo "all $(echo "$options" | wc -w) options of '$sub --help' are in $page"
exit $fail
