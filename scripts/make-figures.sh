#!/usr/bin/env bash
# Regenerates docs/figures/sample_residuals.svg and .png: the horizontal residual map of the
# sample job as scripts/run-sample.sh runs it (geodetic control, check points CP1-CP3, --snoop).
#
#   scripts/make-figures.sh [PATH_TO_GEORIENT]      default build/apps/georient (GEORIENT_BUILD)
#
# The SVG comes from `georient solve ... --plot FILE.svg`. A georient without --plot (before the
# flag was wired) falls back to the QA test program, which writes the same SVG on request
# (GEORIENT_QA_OUTPUT_DIR; tests/qa_report_test.cpp).
#
# rsvg-convert (Debian package librsvg2-bin) turns the SVG into the PNG. It is a tool for the
# documentation only, NOT a build or test dependency of georient. xmllint (libxml2-utils) is
# used to check the SVG when it is installed.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GEORIENT_BUILD:-$root/build}
georient=${1:-$build/apps/georient}
figures=$root/docs/figures
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if ! command -v rsvg-convert >/dev/null; then
  echo "make-figures.sh: needs rsvg-convert: sudo apt-get install librsvg2-bin" >&2
  exit 1
fi

cd "$root"
if "$georient" solve --help 2>/dev/null | grep -q -- '--plot'; then
  "$georient" solve sample_data/model.csv sample_data/control_geodetic.csv \
    --control-frame geodetic --check CP1,CP2,CP3 --snoop --plot "$tmp/sample_residuals.svg" --quiet
else
  echo "make-figures.sh: $georient has no --plot; using the QA test program" >&2
  GEORIENT_QA_OUTPUT_DIR=$tmp "${QA_TEST:-$build/tests/georient_unit_tests}" \
    --gtest_filter='QaReport.WritesSampleOutputsOnRequest' >/dev/null
fi

if command -v xmllint >/dev/null; then
  xmllint --noout "$tmp/sample_residuals.svg"
fi
mkdir -p "$figures"
cp "$tmp/sample_residuals.svg" "$figures/sample_residuals.svg"
# 1.5x: sharp on high-density screens, still small (~100 kB).
rsvg-convert --zoom 1.5 --background-color white --format png \
  --output "$figures/sample_residuals.png" "$figures/sample_residuals.svg"
echo "wrote $figures/sample_residuals.svg and $figures/sample_residuals.png"
