# Check-point accuracy figures and propagated precision (issue 19 items 5 and 6; included from
# tests/cli/CMakeLists.txt). The sample job with three check points: the report states the
# standards' figures and warns that three check points are too few for a formal statement; the
# transform file of an adjustment carries the parameter covariance and `apply --sigma` writes each
# point's standard deviations and correlations, which read back as control sigmas.
set(_acc ${_work}/accuracy)
add_test(NAME cli.accuracy.setup COMMAND ${CMAKE_COMMAND} -E make_directory ${_acc})
set_tests_properties(cli.accuracy.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_accuracy_dir
  FIXTURES_REQUIRED cli_inputs)  # after cli.setup, which empties the work folder

cli_case(accuracy.solve SETUP cli_accuracy REQUIRES cli_accuracy_dir
  ARGS --exit 0 --stdout "Check-point accuracy \\(3 points. error = fitted model - control, m"
  --stdout "RMSE_H \\(horizontal, radial\\) [0-9.]+, RMSE_V [0-9.]+"
  --stdout "CE90 [0-9.]+ m \\(1.5175 RMSE_H\\), LE90 [0-9.]+ m \\(1.6449 RMSE_V\\)"
  --stdout "NSSDA 95 %: horizontal [0-9.]+ m \\(1.7308 RMSE_r. [0-9.]+ by 1.22385"
  --stdout "RMSE_H = [0-9]+\\.[0-9][0-9] cm\\. \\(not a formal"
  --stdout "NOTE  3 check points: fewer than the 30 ASPRS \\(2023\\) asks for a formal accuracy"
  --file-regex ${_acc}/refined.report.json "\"check_accuracy\": \\{"
  --file-regex ${_acc}/refined.report.json "\"nssda_vertical_95\": [0-9.e-]+"
  --file-regex ${_acc}/refined.report.html "<h2>Check-point accuracy</h2>"
  --file-regex ${_acc}/refined.transform.json "\"covariance\": \\{"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv --control-frame utm:32N
  --check CP1,CP2,CP3 --refine --json ${_acc}/refined.report.json
  --report ${_acc}/refined.report.html --transform-out ${_acc}/refined.transform.json)
# Without check points there is no accuracy section (and no warning about their number): exit 8
# if the report has one, 9 if the solve fails.
cli_case(accuracy.no_check_points ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  out=$("$0" solve "$1" "$2" --control-frame utm:32N) || exit 9
  if printf '%s\n' "$out" | grep -qE 'Check-point accuracy|check points: fewer'
  then exit 8
  fi
  printf '%s\n' "$out" | grep -q '^RMS (m)'
]=] ${_bin} ${_sample}/model.csv ${_sample}/control_utm32n.csv)
cli_case(accuracy.plain_solve SETUP cli_accuracy_plain REQUIRES cli_accuracy_dir
  ARGS --exit 0 -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv
  --control-frame utm:32N --quiet --transform-out ${_acc}/plain.transform.json)

cli_case(accuracy.apply_sigma SETUP cli_accuracy_sigma REQUIRES cli_accuracy
  ARGS --exit 0 --stdout "points -> "
  --file-regex ${_acc}/sigma_utm.csv "^id,e,n,h,sigma_e,sigma_n,sigma_h,r_e_n,r_e_h,r_n_h$"
  --file-regex ${_acc}/sigma_utm.csv "^GCP01,[0-9.]+,[0-9.]+,[0-9.]+,0\\.0[0-9]+,0\\.0[0-9]+,0\\.0[0-9]+,-?0\\.[0-9]+"
  -- ${_bin} apply ${_acc}/refined.transform.json ${_sample}/model.csv ${_acc}/sigma_utm.csv
  --sigma)
cli_case(accuracy.apply_sigma_geodetic REQUIRES cli_accuracy
  ARGS --exit 0
  --file-regex ${_acc}/sigma_llh.csv "^id,lat,lon,h,sigma_lat,sigma_lon,sigma_h,r_lat_lon,r_lat_h,r_lon_h$"
  -- ${_bin} apply ${_acc}/refined.transform.json ${_sample}/model.csv ${_acc}/sigma_llh.csv
  --sigma --to geodetic)
# The output reads back as a control file with full covariances (sigma and correlation columns).
cli_case(accuracy.sigma_reads_back REQUIRES cli_accuracy_sigma
  ARGS --exit 0 --stdout "status +ok"
  -- ${_bin} solve ${_sample}/model.csv ${_acc}/sigma_utm.csv --control-frame utm:32N --refine)
cli_case(accuracy.apply_sigma_needs_covariance REQUIRES cli_accuracy_plain
  ARGS --exit 1 --no-file ${_acc}/refused.csv
  --stderr "plain.transform.json: --sigma: no \"covariance\" in this transform file \\(it comes from a solve with an adjustment"
  -- ${_bin} apply ${_acc}/plain.transform.json ${_sample}/model.csv ${_acc}/refused.csv --sigma)
cli_case(accuracy.apply_sigma_cloud_refused REQUIRES cli_accuracy
  ARGS --exit 2 --no-file ${_acc}/refused.ply
  --stderr "--sigma applies to coordinate files. .*model_cloud.ply is read as a point cloud"
  -- ${_bin} apply ${_acc}/refined.transform.json ${_sample}/model_cloud.ply ${_acc}/refused.ply
  --sigma)

# Held parameters (--kind site4/site5/translation, --fix): the transform file carries their
# covariance too; apply --sigma with it is in survey.cmake (survey19.apply_sigma_held_scale).
cli_case(accuracy.held_solve SETUP cli_accuracy_held REQUIRES cli_accuracy_dir
  ARGS --exit 0 -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv
  --control-frame utm:32N --quiet --refine --fix scale=23.5 --transform-out
  ${_acc}/held.transform.json)
