# `georient icp` end to end (included from tests/cli/CMakeLists.txt): a converged registration
# writes its transform and exits 0; one that hits the iteration limit exits 3, reports its final
# RMS, overlap and iterations, and writes the transform only with --write-unconverged.
set(_icp ${_work}/icp)
# A bumpy 20 x 20 surface and the same surface rotated 3 degrees about z and shifted.
add_test(NAME cli.icp.setup COMMAND ${GEORIENT_BASH} -c [=[
  set -e; mkdir -p "$0"
  awk 'BEGIN { for (i = 0; i < 20; i++) for (j = 0; j < 20; j++) {
    x = i * 0.1; y = j * 0.1; z = 0.3 * sin(3 * x) * cos(2 * y) + 0.05 * x * y;
    printf "%.12f %.12f %.12f\n", x, y, z } }' > "$0/source.xyz"
  awk 'BEGIN { a = 3 * atan2(0, -1) / 180; c = cos(a); s = sin(a) }
    { printf "%.12f %.12f %.12f\n", c * $1 - s * $2 + 0.02, s * $1 + c * $2 - 0.01, $3 + 0.005 }' \
    "$0/source.xyz" > "$0/target.xyz"
]=] ${_icp})
set_tests_properties(cli.icp.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_icp
  FIXTURES_REQUIRED cli_inputs)

cli_case(icp.converged REQUIRES cli_icp
  ARGS --exit 0 --stdout "status +converged" --stdout "overlap +100 % of the source points"
  --file-regex ${_icp}/converged.json "\"method\": \"icp\\+exact_so3\""
  -- ${_bin} icp ${_icp}/source.xyz ${_icp}/target.xyz --transform-out ${_icp}/converged.json)
cli_case(icp.not_converged REQUIRES cli_icp
  ARGS --exit 3 --stdout "status +max_iterations" --stdout "iterations 1 \\(limit 1\\)"
  --stderr "not converged: .*final RMS [0-9.e-]+, overlap 100 %, 1 iterations.*no transform file written"
  --no-file ${_icp}/unconverged.json
  -- ${_bin} icp ${_icp}/source.xyz ${_icp}/target.xyz --max-iterations 1
  --transform-out ${_icp}/unconverged.json)
cli_case(icp.not_converged_written REQUIRES cli_icp
  ARGS --exit 3 --stderr "transform written because of --write-unconverged"
  --file-regex ${_icp}/forced.json "\"method\": \"icp\\(unconverged\\)\\+exact_so3\""
  -- ${_bin} icp ${_icp}/source.xyz ${_icp}/target.xyz --max-iterations 1
  --transform-out ${_icp}/forced.json --write-unconverged)
