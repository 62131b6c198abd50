#!/usr/bin/env bash
# Every GoogleTest suite is named after its module (issue 15 item 7): the suites of
# tests/closed_form_test.cpp start with ClosedForm, those of qa_report_test.cpp with QaReport, ...
#   suite_names.sh TESTS_DIR
set -u
dir=$1 fail=0 count=0
for f in "$dir"/*_test.cpp; do
  module=$(basename "$f" _test.cpp)
  prefix=$(printf '%s' "$module" | sed -E 's/(^|_)([a-z])/\U\2/g')  # closed_form -> ClosedForm
  for suite in $(grep -ohE '^(TEST|TEST_F|TEST_P|TYPED_TEST)\([A-Za-z0-9_]+' "$f" | sed -E 's/^[A-Z_]+\(//' | sort -u); do
    count=$((count + 1))
    case $suite in
      "$prefix"*) ;;
      *) echo "FAIL: $(basename "$f"): suite $suite does not start with $prefix"; fail=1 ;;
    esac
  done
done
[ $count -gt 0 ] || { echo "FAIL: no suites found in $dir"; exit 1; }
[ $fail -eq 0 ] && echo "all $count suites are named after their module"
exit $fail
