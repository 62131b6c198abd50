# Issue 19 leftovers (included from tests/cli/CMakeLists.txt): held-parameter solves write their
# covariance into the transform file (in the full model's parameters, what the held ones fix
# exactly zero) and `apply --sigma` propagates it; the text, JSON and HTML reports name the
# constrained closed form as the initial estimate; ASPRS 2023 folds the check survey's own
# accuracy into the product's.
set(_sv ${_work}/survey19)  # not survey/: survey_files.cmake writes there
set(_svd ${_src}/survey)
add_test(NAME cli.survey19.setup COMMAND ${CMAKE_COMMAND} -E make_directory ${_sv})
set_tests_properties(cli.survey19.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_survey19_dir
  FIXTURES_REQUIRED cli_inputs)  # after cli.setup, which empties the work folder

# site4: omega_x, omega_y have zero rows; the start is the 2-D Procrustes, in all three reports.
cli_case(survey19.site4_solve SETUP cli_survey19_site4 REQUIRES cli_survey19_dir
  ARGS --exit 0
  --stdout "^Initial estimate  constrained closed form \\(held rx=0,ry=0\\): rotation about the vertical by a 2-D Procrustes in the horizontal plane, the shifts from the weighted centroids on all 6 control points, unit weights$"
  --file-regex ${_sv}/site4.transform.json "\"parameters\": \\[\"omega_x\", \"omega_y\", \"omega_z\", \"T0_x\", \"T0_y\", \"T0_z\"\\]"
  --file-regex ${_sv}/site4.transform.json "\"matrix\": \\[.0, 0, 0, 0, 0, 0\\],"
  --file-regex ${_sv}/site4.report.json "\"method\": \"constrained\""
  --file-regex ${_sv}/site4.report.json "\"description\": \"constrained closed form \\(held rx=0,ry=0\\): rotation about the vertical by a 2-D Procrustes"
  --file-regex ${_sv}/site4.report.html "The constrained closed form \\(held rx=0,ry=0\\): rotation about the vertical by a 2-D Procrustes in the horizontal plane, the shifts from the weighted centroids on all 6 control points"
  -- ${_bin} solve ${_good}/model.csv ${_src}/control_types/control_site4.csv --kind site4
  --refine --json ${_sv}/site4.report.json --report ${_sv}/site4.report.html
  --transform-out ${_sv}/site4.transform.json)
# apply --sigma works for it; a rotation about the vertical alone leaves the height SD the same
# everywhere and uncorrelated with the horizontal (exit 8 if not; 9: apply failed).
cli_case(survey19.site4_apply_sigma REQUIRES cli_survey19_site4 ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  "$0" apply "$1" "$2" "$3" --sigma || exit 9
  lines=$(grep -c '^P[0-9]' "$3")
  [ "$lines" = 6 ] || exit 8
  [ "$(grep '^P[0-9]' "$3" | cut -d, -f7 | sort -u | wc -l)" = 1 ] || exit 8
  [ "$(grep '^P[0-9]' "$3" | cut -d, -f5 | sort -u | wc -l)" -gt 1 ] || exit 8  # horizontal varies
  ! grep '^P[0-9]' "$3" | cut -d, -f9,10 | grep -qv '^0,0$' || exit 8
]=] ${_bin} ${_sv}/site4.transform.json ${_good}/model.csv ${_sv}/site4_sigma.csv)

# Translation only: every point gets the same SD, the adjustment's translation SD (the text
# report's 4 decimals), and zero rows for all three rotations.
cli_case(survey19.translation_solve SETUP cli_survey19_translation REQUIRES cli_survey19_dir
  ARGS --exit 0
  --stdout "^Initial estimate  constrained closed form \\(held rx=0,ry=0,rz=0\\): translation only \\(R = I\\), the shifts from the weighted centroids on all 6"
  --stdout "precision \\(a posteriori\\): translation at the model centroid 0\\.00[0-9][0-9] 0\\.00[0-9][0-9] 0\\.00[0-9][0-9] units"
  --file-regex ${_sv}/translation.transform.json "\"matrix\": \\[.0, 0, 0, 0, 0, 0\\],"
  -- ${_bin} solve ${_good}/model.csv ${_svd}/control_shift.csv --kind translation --refine
  --transform-out ${_sv}/translation.transform.json)
cli_case(survey19.translation_apply_sigma REQUIRES cli_survey19_translation ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  sd=$("$0" solve "$2" "$4" --kind translation --refine |
       sed -n 's/.*translation at the model centroid \([0-9.]*\) \([0-9.]*\) \([0-9.]*\) units.*/\1,\2,\3/p')
  [ -n "$sd" ] || exit 9
  "$0" apply "$1" "$2" "$3" --sigma || exit 9
  [ "$(grep -c '^P[0-9]' "$3")" = 6 ] || exit 8
  rows=$(grep '^P[0-9]' "$3" | cut -d, -f5-10 | sort -u)
  [ "$(printf '%s\n' "$rows" | wc -l)" = 1 ] || exit 8     # one SD for every point
  got=$(printf '%s\n' "$rows" | awk -F, '{printf "%.4f,%.4f,%.4f", $1, $2, $3}')
  [ "$got" = "$sd" ] || exit 8
]=] ${_bin} ${_sv}/translation.transform.json ${_good}/model.csv ${_sv}/translation_sigma.csv
  ${_svd}/control_shift.csv)

# A subset without an exact closed form: the report names the full-rotation start it refined.
cli_case(survey19.fix_shift_initial_estimate REQUIRES cli_survey19_dir
  ARGS --exit 0
  --stdout "^  status   ok: constrained start \\(held tz=50\\): the SVD \\(Kabsch\\) rotation of the centred moments, the free shifts from the weighted centroids. refined by the adjustment$"
  --stdout "^Initial estimate  constrained start \\(held tz=50\\): the SVD \\(Kabsch\\) rotation"
  -- ${_bin} solve ${_good}/model.csv ${_src}/control_types/control_site4.csv --kind rigid
  --fix tz=50)

# The held scale of accuracy.cmake (--fix scale=23.5): apply --sigma now works (it refused before).
cli_case(survey19.apply_sigma_held_scale REQUIRES cli_accuracy_held
  ARGS --exit 0 --stdout "points -> "
  --file-regex ${_acc}/held.csv "^id,e,n,h,sigma_e,sigma_n,sigma_h,r_e_n,r_e_h,r_n_h$"
  --file-regex ${_acc}/held.csv "^GCP01,[0-9.]+,[0-9.]+,[0-9.]+,0\\.0[0-9]+,0\\.0[0-9]+,0\\.0[0-9]+,-?0\\.[0-9]+"
  --file-regex ${_acc}/held.transform.json "\"parameters\": \\[\"omega_x\", \"omega_y\", \"omega_z\", \"T0_x\", \"T0_y\", \"T0_z\", \"log_scale\"\\]"
  --file-regex ${_acc}/held.transform.json "\\[0, 0, 0, 0, 0, 0, 0\\].,"
  -- ${_bin} apply ${_acc}/held.transform.json ${_sample}/model.csv ${_acc}/held.csv --sigma)

# batch: a held model's transform file is written with its covariance (a failed write before)
# and is the one solve writes.
cli_case(survey19.batch_held REQUIRES cli_survey19_site4 ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  d=$1/batch_held
  rm -rf "$d"
  mkdir -p "$d" || exit 9
  printf 'id,model,control,kind,refine,output\nsite4,%s,%s,site4,yes,%s\n' "$2" "$3" "$d/out" >"$d/m.csv"
  "$0" batch "$d/m.csv" --quiet || exit 9
  grep -q '"covariance": {' "$d/out/site4.transform.json" || exit 8
  cmp "$d/out/site4.transform.json" "$1/site4.transform.json" || exit 8
  "$0" apply "$d/out/site4.transform.json" "$2" "$d/sigma.csv" --sigma || exit 8
]=] ${_bin} ${_sv} ${_good}/model.csv ${_src}/control_types/control_site4.csv)

# ASPRS 2023: --check-survey-rmse H,V folds the check survey's own accuracy into the statements
# (3.33 cm from the sample's check points and 1 cm of their survey: sqrt(3.33^2 + 1^2) = 3.47),
# in the text, JSON and HTML reports; the other figures stay the check points' own.
cli_case(survey19.asprs_folded REQUIRES cli_survey19_dir
  ARGS --exit 0
  --stdout "RMSE_H \\(horizontal, radial\\) 0\\.0333, RMSE_V 0\\.0177"
  --stdout "with the check survey \\(ASPRS 2023, sqrt\\(RMSE_1\\^2 \\+ RMSE_2\\^2\\)\\): RMSE_H 0\\.0347 \\(RMSE_H2 0\\.0100\\), RMSE_V 0\\.0267 \\(RMSE_V2 0\\.0200\\) m"
  --stdout "RMSE_H = 3\\.47 cm \\(RMSE_H ="
  --stdout "NOTE  the ASPRS statements include the check survey's own accuracy"
  --file-regex ${_sv}/asprs.report.json "\"includes_check_survey\": true"
  --file-regex ${_sv}/asprs.report.json "\"rmse_h_with_check_survey\": 0\\.0347[0-9]+"
  --file-regex ${_sv}/asprs.report.json "\"check_survey_rmse_v\": 0\\.02,"
  --file-regex ${_sv}/asprs.report.html "RMSE<sub>H</sub> with the check survey"
  --file-regex ${_sv}/asprs.report.html "was found to be RMSE_H = 3\\.47 cm \\(RMSE_H = sqrt"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv --control-frame utm:32N
  --check CP1,CP2,CP3 --check-survey-rmse 0.01,0.02 --json ${_sv}/asprs.report.json
  --report ${_sv}/asprs.report.html)
# Without it the note says none was given; a malformed value is a usage error.
cli_case(survey19.asprs_not_given ARGS --exit 0
  --stdout "NOTE  ASPRS Edition 2 also includes the check survey's own accuracy in the product's"
  --stdout "none was given \\(--check-survey-rmse H,V\\)"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv --control-frame utm:32N
  --check CP1,CP2,CP3)
cli_case(survey19.asprs_bad_value ARGS --exit 2
  --stderr "--check-survey-rmse: '0\\.01,-1': V \\('-1'\\): negative"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_utm32n.csv --control-frame utm:32N
  --check CP1,CP2,CP3 --check-survey-rmse 0.01,-1)
# The batch manifest column: "H;V" reaches the job's report.
cli_case(survey19.asprs_batch_column REQUIRES cli_survey19_dir ARGS --exit 0 -- ${GEORIENT_BASH} -c [=[
  d=$1/batch_asprs
  rm -rf "$d"
  mkdir -p "$d" || exit 9
  printf 'id,model,control,control_frame,check,check_survey_rmse,output\nj,%s,%s,utm:32N,CP1\073CP2\073CP3,0.01\0730.02,%s\n' "$2" "$3" "$d/out" >"$d/m.csv"
  "$0" batch "$d/m.csv" --quiet || exit 9
  grep -q 'RMSE_H 0.0347 (RMSE_H2 0.0100)' "$d/out/j.report.txt" || exit 8
]=] ${_bin} ${_sv} ${_sample}/model.csv ${_sample}/control_utm32n.csv)
