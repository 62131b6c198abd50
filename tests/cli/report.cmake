# Issue 14 (report side): the reports tell one story, in the user's units. The unit tests
# (tests/qa_report_test.cpp) check every rendering in detail; these cases check the binary's
# options and streams: --units, the sigma0 warning on stderr, the HTML header's command line.
set(_rep ${_work}/report)

# With --snoop the block titled "Transform" is the final one; the JSON says so (version 2).
cli_case(report.snoop_final_transform
  ARGS --exit 0 --stdout "^Transform .*final: data snooping, then a least-squares adjustment on 11 points"
  --stdout "^Initial estimate  closed form arun_svd on all 12 control points, GCP07 included"
  --stdout "points   12 control \\(11 in the final fit. rejected: GCP07\\), 3 check"
  --stdout "w-test on the 11 points of the final fit: .*no point rejected \\(after removing GCP07\\)"
  --file-regex ${_rep}_snoop.json "\"georient_report\": 2"
  --file-regex ${_rep}_snoop.json "\"estimated_by\": \"adjustment\""
  --file-regex ${_rep}_snoop.geojson "\"method\": \"arun_svd\\+refined\""
  --file-regex ${_rep}_snoop.html "class=\"command-line\">.*solve .*--snoop"
  --file-regex ${_rep}_snoop.html "WGS84 geodetic latitude, longitude"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_geodetic.csv --control-frame geodetic
  --check CP1,CP2,CP3 --snoop --json ${_rep}_snoop.json --report ${_rep}_snoop.html
  --geojson ${_rep}_snoop.geojson)

# A local control frame: "units" unless --units says; then that unit everywhere.
cli_case(report.units_unknown
  ARGS --exit 0 --stdout "units    unknown" --stdout "RMS \\(units\\)"
  --file-regex ${_rep}_units.json "\"unit\": \"units\""
  -- ${_bin} solve ${_good}/model.csv ${_good}/control.csv --json ${_rep}_units.json)
cli_case(report.units_usft
  ARGS --exit 0 --stdout "units    usft" --stdout "RMS \\(usft\\)" --stdout "translation .* usft$"
  --file-regex ${_rep}_usft.json "\"unit\": \"usft\""
  --file-regex ${_rep}_usft.html "<th>horizontal \\(usft\\)</th>"
  --file-regex ${_rep}_usft.svg ">x \\(usft\\)</text>"
  -- ${_bin} solve ${_good}/model.csv ${_good}/control.csv --units usft --json ${_rep}_usft.json
  --report ${_rep}_usft.html --plot ${_rep}_usft.svg)
cli_case(report.units_bad ARGS --exit 2 --stderr "--units: unknown unit 'yd' \\(m, ft, usft, mm, cm\\)"
  --no-file ${_rep}_bad.json
  -- ${_bin} solve ${_good}/model.csv ${_good}/control.csv --units yd --json ${_rep}_bad.json)
cli_case(report.units_earth_tied ARGS --exit 2 --stderr "--units ft: the control frame 'geodetic' is Earth-tied"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_geodetic.csv --control-frame geodetic
  --units ft)

# sigma0 far from 1 (here ~0: exact data with centimetre sigmas): a warning on stderr and in the
# reports, exit 0 (the transform is fine; the sigmas are suspect).
cli_case(report.sigma0_warning
  ARGS --exit 0 --stderr "WARNING: sigma0 = .*sigmas may be in the wrong unit \\(mm vs m\\?\\)"
  --stdout "WARNING  sigma0"
  --file-regex ${_rep}_sigma.json "wrong unit"
  -- ${_bin} solve ${_good}/model.csv ${_good}/control_sigma.csv --refine --json ${_rep}_sigma.json)

# The HTML header's command line quotes an argument the shell would split.
cli_case(report.command_line_quoted
  ARGS --exit 0 --file-regex "${_rep} quoted.html" "--report &#39.[^ ]*report quoted.html&#39."
  --file-regex "${_rep} quoted.html" "<time class=\"created\" datetime=\"[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z\">"
  --file-regex "${_rep} quoted.html" "georient [0-9]+\\.[0-9]+\\.[0-9]+"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv --control-frame utm:32N
  --check CP1,CP2,CP3 --quiet --report "${_rep} quoted.html")
