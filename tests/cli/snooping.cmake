# Data snooping's limits end to end (included from tests/cli/CMakeLists.txt): with the ids of 9 of
# the 12 control points shuffled, snooping must not remove most of the control and answer "ok";
# it stops at a fifth of the points and fails (exit 3) saying the correspondences are probably
# wrong. The sample job itself (one blunder) is still answered.
set(_snoop ${_work}/snoop)
add_test(NAME cli.snoop.setup COMMAND ${GEORIENT_BASH} -c [=[
  set -e; mkdir -p "$1"
  awk -F, 'BEGIN { OFS = "," }
    /^GCP0[1-9],/ { k = substr($1, 4, 2) + 0; $1 = sprintf("GCP%02d", k % 9 + 1) } { print }' \
    "$0" > "$1/control_shuffled.csv"
]=] ${_sample}/control_geodetic.csv ${_snoop})
set_tests_properties(cli.snoop.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_snoop
  FIXTURES_REQUIRED cli_inputs)

cli_case(snoop.shuffled_ids_fail REQUIRES cli_snoop
  ARGS --exit 3 --no-file ${_snoop}/shuffled.transform.json
  --stderr "data snooping: point [0-9]+ is rejected \\(2 removed before it\\), and removing it would take out more than 2 of the 12 points"
  --stderr "the correspondences are probably wrong \\(check the point ids\\)"
  --stderr "removed before it: GCP[0-9]+, GCP[0-9]+"
  -- ${_bin} solve ${_sample}/model.csv ${_snoop}/control_shuffled.csv --control-frame geodetic
  --check CP1,CP2,CP3 --snoop --quiet --transform-out ${_snoop}/shuffled.transform.json)
cli_case(snoop.sample_one_blunder ARGS --exit 0
  --stdout "rejected: GCP07 \\(removal 1," --stdout "global test: .*: passed"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_geodetic.csv --control-frame geodetic
  --check CP1,CP2,CP3 --snoop)
