# Files from other tools (docs/USER_GUIDE.md "Files from other tools"): total-station exports
# without a header (--columns), header aliases with units, descriptive columns, European decimal
# commas, sigma units; and the hints where users go wrong. The example files are in good/ and
# bad/; the guide shows the same files. (A ';' in a regex would split the CMake list: '.' there.)
set(_sf ${_work}/survey)

# Column mapping: a PNEZD export (id, north, east, height, description), headerless.
cli_case(survey.pnezd ARGS --exit 0 --stdout "status +ok" --stdout "scale +2\\.000000000000"
  --stdout "6 control"
  -- ${_bin} solve ${_m} ${_good}/station_pnezd.txt --control-columns PNEZD)
cli_case(survey.pnezd.needs_columns ARGS --exit 1
  --stderr [=[station_pnezd\.txt:1: 5 columns and no header: name the columns with a header line .* or --columns]=]
  -- ${_bin} solve ${_m} ${_good}/station_pnezd.txt)
cli_case(survey.columns.bad_letter ARGS --exit 2
  --stderr [=[usage: --control-columns "PNXZ": letter X is not one of P \(point id\)]=]
  -- ${_bin} solve ${_m} ${_good}/station_pnezd.txt --control-columns PNXZ)
# apply: the description column is copied, the coordinates mapped.
cli_case(survey.apply_pnezd ARGS --exit 0 --stdout "6 points"
  --file-regex ${_sf}.pnezd.csv "^id,x,y,z,description$"
  --file-regex ${_sf}.pnezd.csv "^P3,300,640,908,GCP nail$"
  -- ${_bin} apply ${_tl} ${_good}/station_pnezd.txt ${_sf}.pnezd.csv --columns PNEZD)

# OPK angles after the coordinates never become sigmas: an error without names ...
cli_case(survey.opk_headerless ARGS --exit 1
  --stderr [=[model_opk\.txt:2: 7 columns and no header]=]
  -- ${_bin} solve ${_good}/model_opk.txt ${_c})
cli_case(survey.opk_columns ARGS --exit 0 --stdout "status +ok" --stdout "weights +unit"
  -- ${_bin} solve ${_good}/model_opk.txt ${_c} --model-columns id,x,y,z,skip,skip,skip)
# ... and named columns the reader does not know stay errors unless --ignore-columns says so.
cli_case(survey.opk_header_unknown ARGS --exit 1
  --stderr [=[model_opk_header\.csv:1: column 5 \("omega"\): unknown column name .*--ignore-columns]=]
  -- ${_bin} solve ${_good}/model_opk_header.csv ${_c})
cli_case(survey.opk_header_ignored ARGS --exit 0 --stdout "status +ok"
  -- ${_bin} solve ${_good}/model_opk_header.csv ${_c} --ignore-columns omega,phi,kappa)
cli_bad_solve(headerless_sigma ${_m} ${_bad}/headerless_sigma.csv 1
  [=[headerless_sigma\.csv:2: 5 columns and no header]=])

# Header aliases with units; a sigma in mm becomes 0.01 m: weights 1/sigma^2 = 10000.
cli_case(survey.units_header ARGS --exit 0 --stdout "status +ok" --stdout "weights +1/sigma\\^2"
  --file-regex ${_sf}.units.json [=["weight": (10000|9999\.9999999)]=]
  -- ${_bin} solve ${_m} ${_good}/control_units.csv --weights sigma --json ${_sf}.units.json)
cli_bad_solve(utm_feet ${_m} ${_bad}/utm_feet.csv 1
  [=[utm_feet\.csv:1: column 2 \("Easting \[ft\]"\): unit ft, but utm coordinates are metres]=]
  --control-frame utm:32N)
# --sigma-unit mm: the mm file gives the metre file's adjustment (sigma0 of the sample block).
cli_case(survey.sigma_unit_mm ARGS --exit 0 --stdout "3 check" --stdout "sigma0 4\\.0223 "
  -- ${_bin} solve ${_sample}/model.csv ${_good}/control_utm32n_sigma_mm.csv
  --control-frame utm:32N --refine --sigma-unit mm --check "CP1, CP2,CP3")
cli_case(survey.sigma_unit_missing ARGS --exit 0 --stdout "sigma0 0\\.0064 "
  -- ${_bin} solve ${_sample}/model.csv ${_good}/control_utm32n_sigma_mm.csv
  --control-frame utm:32N --refine --check CP1,CP2,CP3)
cli_case(survey.sigma_unit_bad ARGS --exit 2 --stderr [=[usage: --sigma-unit: unknown unit 'inch']=]
  -- ${_bin} solve ${_m} ${_c} --sigma-unit inch)

# Decimal commas: detected in a ';' file, forced for a tab file; the hint in a ',' file.
cli_case(survey.decimal_comma ARGS --exit 0 --stdout "status +ok" --stdout "scale +2\\.000000000000"
  -- ${_bin} solve ${_m} ${_good}/control_decimal_comma.csv)
cli_case(survey.decimal_comma_tab ARGS --exit 0 --stdout "status +ok"
  --stdout "scale +2\\.000000000000"
  -- ${_bin} solve ${_m} ${_good}/control_tab_decimal_comma.txt --decimal-comma)
cli_case(survey.decimal_comma_tab_unforced ARGS --exit 1
  --stderr [=[control_tab_decimal_comma\.txt:2: .*decimal comma\?]=]
  -- ${_bin} solve ${_m} ${_good}/control_tab_decimal_comma.txt)
cli_bad_solve(decimal_comma_in_comma_file ${_m} ${_bad}/decimal_comma_in_comma_file.csv 1
  [=[decimal_comma_in_comma_file\.csv:2: 7 columns, expected 4 as in the header \(line 1\) \(decimal comma\?]=])
cli_bad_solve(mixed_decimal_separators ${_m} ${_bad}/mixed_decimal_separators.csv 1
  [=[mixed_decimal_separators\.csv:3: column 2 \("120\.5"\): decimal point, but line 2 has a decimal comma]=])
cli_case(survey.apply_decimal_comma ARGS --exit 0
  --file-regex ${_sf}.dc.csv "^id,x,y,z,Description$" --file-regex ${_sf}.dc.csv "^P1,300,600,900,Grenzstein$"
  -- ${_bin} apply ${_tl} ${_good}/control_decimal_comma.csv ${_sf}.dc.csv)

# Hints. Ids that differ only in case:
cli_case(survey.hint.case_ids ARGS --exit 3
  --stderr [=[warning: 0 common points. 6 ids match if case is ignored \(model 'P1', control 'p1'\)]=]
  -- ${_bin} solve ${_m} ${_good}/control_lowercase_ids.csv)
# A lat/lon file read as local: by its header, and by its numbers.
cli_case(survey.hint.geodetic_header ARGS --exit 1
  --stderr [=[control_geodetic\.csv:4: column 2 \("lat"\): .*looks like geodetic: use --control-frame geodetic]=]
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_geodetic.csv)
cli_case(survey.hint.geodetic_numbers ARGS --exit 0
  --stderr [=[warning: .*control_latlon_noheader\.txt looks like geodetic .*use --control-frame geodetic]=]
  -- ${_bin} solve ${_m} ${_good}/control_latlon_noheader.txt --quiet)
cli_case(survey.hint.geodetic_numbers_right ARGS --exit 0 --not-stderr "looks like geodetic"
  -- ${_bin} solve ${_m} ${_good}/control_latlon_noheader.txt --control-frame geodetic --quiet)
# apply --to utm:31N/33N for a zone-32 block: the distance from the central meridian.
set(_tg ${_work}/sample_geodetic.transform.json)
cli_case(survey.hint.apply_wrong_zone REQUIRES cli_sample_geodetic ARGS --exit 0
  --stderr [=[warning: points of the output lie up to 6\.5[0-9] deg from the central meridian of UTM zone 33N \(15 deg\).*which is in zone 32]=]
  -- ${_bin} apply ${_tg} ${_sample}/model.csv ${_sf}.utm33.csv --to utm:33N)
cli_case(survey.hint.apply_right_zone REQUIRES cli_sample_geodetic ARGS --exit 0
  --not-stderr "warning"
  -- ${_bin} apply ${_tg} ${_sample}/model.csv ${_sf}.utm32.csv --to utm:32N)
cli_case(survey.apply_zone31 REQUIRES cli_sample_geodetic SETUP cli_survey_utm31 ARGS --exit 0
  --stderr "UTM zone 31N"
  -- ${_bin} apply ${_tg} ${_sample}/model.csv ${_sf}.utm31.csv --to utm:31N)
# ... and control in a zone it does not belong to.
cli_case(survey.hint.control_wrong_zone REQUIRES cli_survey_utm31 ARGS --exit 0
  --stderr [=[warning: points of .*utm31\.csv lie up to 5\.5[0-9] deg from the central meridian of UTM zone 31N \(3 deg\)]=]
  -- ${_bin} solve ${_sample}/model.csv ${_sf}.utm31.csv --control-frame utm:31N --quiet)
# The northern block written in zone 32S (false northing 10000 km): apply and solve say so.
cli_case(survey.apply_zone32s REQUIRES cli_sample_geodetic SETUP cli_survey_utm32s ARGS --exit 0
  --stderr [=[warning: points of the output lie in the northern hemisphere, but the frame is UTM zone 32S]=]
  -- ${_bin} apply ${_tg} ${_sample}/model.csv ${_sf}.utm32s.csv --to utm:32S)
cli_case(survey.hint.control_hemisphere REQUIRES cli_survey_utm32s ARGS --exit 0
  --stderr [=[warning: points of .*utm32s\.csv lie in the northern hemisphere, but the frame is UTM zone 32S]=]
  -- ${_bin} solve ${_sample}/model.csv ${_sf}.utm32s.csv --control-frame utm:32S --quiet)
# --check with blanks; --robust 0; an unknown --check id is a usage error.
cli_case(survey.check_blanks ARGS --exit 0 --stdout "12 control, 3 check"
  -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_geodetic.csv --control-frame geodetic
  --check "CP1, CP2 , CP3")
cli_bad_solve(usage.robust_zero ${_m} ${_c} 2
  [=[usage: --robust: the inlier threshold must be positive \(metres\), got 0. leave --robust out]=]
  --robust 0)
# The JSON report given to apply.
cli_case(survey.apply_report REQUIRES cli_sample_geodetic ARGS --exit 1 --no-file ${_sf}.fromreport.csv
  --stderr [=[sample_geodetic\.report\.json: this is a report \("georient_report"\), not a transform file. pass the file written by --transform-out]=]
  -- ${_bin} apply ${_work}/sample_geodetic.report.json ${_sample}/model.csv ${_sf}.fromreport.csv)
# apply errors name the point and its line; no output is left.
cli_bad_apply(apply_far_point ${_tl} ${_bad}/apply_far_point.csv 1
  [=[apply_far_point\.csv:3: point 'FAR': the transform maps a point outside the range of a double]=])

# The streamed reader keeps every check: a duplicate id (kept as a hash, confirmed by re-reading).
cli_bad_apply(apply_duplicate_id ${_tl} ${_bad}/duplicate_id.csv 1
  [=[duplicate_id\.csv:5: duplicate point id "P2" \(first on line 3\)]=])

# ASCII outputs: exact shortest round trip by default (1e200 is not cut), --decimals on request.
cli_case(survey.apply_round_trip ARGS --exit 0
  --file-regex ${_sf}.huge.csv [=[^H1,2e\+200,-2e\+200,2e\+200$]=]
  --file-regex ${_sf}.huge.csv [=[^H2,102\.46913578024692,200\.2,299\.4$]=]
  -- ${_bin} apply ${_tl} ${_good}/model_huge.csv ${_sf}.huge.csv)
cli_case(survey.apply_decimals ARGS --exit 0
  --file-regex ${_sf}.dec.csv [=[^P2,120\.000,200\.000,302\.000$]=]
  -- ${_bin} apply ${_tl} ${_m} ${_sf}.dec.csv --decimals 3)
cli_case(survey.apply_decimals_geodetic REQUIRES cli_sample_geodetic ARGS --exit 0
  --file-regex ${_sf}.dec_geo.csv [=[^GCP01,47\.0974212,8\.4942636,426\.90$]=]
  -- ${_bin} apply ${_tg} ${_sample}/model.csv ${_sf}.dec_geo.csv --to geodetic --decimals 2)
cli_case(survey.apply_decimals_range ARGS --exit 2 --stderr "--decimals"
  -- ${_bin} apply ${_tl} ${_m} ${_sf}.dec.csv --decimals 13)

# The man pages list every option of their subcommand's --help.
foreach(sub solve apply batch icp)
  add_test(NAME cli.man_options.${sub}
    COMMAND ${GEORIENT_BASH} ${_src}/man_options.sh ${_bin} ${sub}
    ${PROJECT_SOURCE_DIR}/docs/man/georient-${sub}.1)
  set_tests_properties(cli.man_options.${sub} PROPERTIES LABELS cli TIMEOUT 30)
endforeach()
# --sigma-unit for a control file without sigma columns would change nothing: an error, not ignored.
cli_bad_solve(sigma_unit_without_sigmas ${_m} ${_c} 1
  [=[control\.csv: --sigma-unit mm was given, but the file has no sigma columns]=] --sigma-unit mm)
