# Issue 19 item 1b: partial control points (type horizontal / height) through the binary
# (included from tests/cli/CMakeLists.txt). The sample job with 5 points known in 3-D, 4 known
# only horizontally (GCP07, the sample's blunder, among them) and 3 only in height: the report
# says which is which, prints "—" for the coordinates a point does not have, counts only the
# observed components (u 7, redundancy 5*3 + 4*2 + 3*1 - 7 = 19) and still flags GCP07; the JSON
# report has null there. Refusals: too few 3-D points for the closed form (exit 3, with what it
# started from), partial points without --refine (exit 2), an empty coordinate of a point not
# typed partial and a partial point in ECEF (exit 1, file:line).
set(_pt ${_src}/partial)
set(_ptw ${_work}/partial)

cli_case(partial.sample
  ARGS --exit 0 --stdout "points   12 control, 3 check"
  --stdout "u 7 parameters, redundancy 19"
  --stdout "GCP05 +ctrl-2D +-?[0-9.]+ +-?[0-9.]+ +— +[0-9.]+ +—"
  --stdout "GCP09 +ctrl-1D +— +— +-?[0-9.]+ +— +—"
  --stdout "w-test on the 12 points of the final fit: .*rejects .*GCP07"
  --stdout "GCP09 +- +- +[0-9.]+ +- +- +-?[0-9.]+"
  --file-regex ${_ptw}.json "\"known\": \"horizontal\""
  --file-regex ${_ptw}.json "\"known\": \"height\""
  --file-regex ${_ptw}.json "\"horizontal\": null"
  --file-regex ${_ptw}.html "control \\(height only\\)"
  --stdout "Initial estimate .* on the 5 control points known in 3-D \\(7 partial points not\\)"
  --file-regex ${_ptw}.html "on the 5 control points known in 3-D \\(7 partial points not\\)"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_partial.csv --control-frame utm:32N
  --refine --json ${_ptw}.json --report ${_ptw}.html)
# The numbers in the unknown coordinates are read (checked as numbers) but not used: the same
# report, line for line, but for the file name.
cli_case(partial.placeholders_unused ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  a=$("$0" solve "$1" "$2" --control-frame utm:32N --refine | grep -v '^  control  ') || exit 9
  b=$("$0" solve "$1" "$3" --control-frame utm:32N --refine | grep -v '^  control  ') || exit 9
  [ "$a" = "$b" ]
]=] ${_bin} ${_sample}/model.csv ${_sample}/control_partial.csv ${_pt}/placeholders.csv)
cli_case(partial.too_few_3d_points
  ARGS --exit 3 --stderr "the closed form starts from the control points known in 3-D: 2 of them. the 7 horizontal-only and 3 height-only points join in the adjustment"
  -- ${_bin} solve ${_sample}/model.csv ${_pt}/two_3d_points.csv --control-frame utm:32N --refine)
cli_case(partial.needs_refine
  ARGS --exit 2 --stderr "control points typed horizontal or height .* are used by the adjustment only: add --refine"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_partial.csv --control-frame utm:32N)
cli_case(partial.not_with_snoop
  ARGS --exit 2 --stderr "are not with --snoop, --robust \\(RANSAC\\) or --loo"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_partial.csv --control-frame utm:32N
  --refine --snoop)
cli_bad_solve(partial_empty_height ${_sample}/model.csv ${_pt}/empty_height.csv 1
  "empty_height.csv:3: column 5 \\(\"\"\\): empty coordinate \\(a point known only horizontally or only in height needs the type horizontal or height"
  --control-frame utm:32N --refine)
cli_bad_solve(partial_ecef ${_sample}/model.csv ${_pt}/ecef_horizontal.csv 1
  "ecef_horizontal.csv:3: column 2 \\(\"horizontal\"\\): a point known only horizontally or only in height needs a frame with a height axis"
  --control-frame ecef --refine)
