# End-to-end tests of the real `georient` binary (label `cli`): the sample job, the help texts,
# a corpus of malformed and hostile inputs (bad/, plus binary and large files generated at test
# time by make_inputs.sh), and interrupted runs. Each case runs expect.sh, which checks the exact
# exit code (0 ok, 1 bad input, 2 usage, 3 data that cannot determine the transform), a regex on
# stderr/stdout and what happened to the output files. Run: ctest -L cli
if(NOT TARGET georient_cli)  # GEORIENT_BUILD_APPS=OFF: nothing to test
  return()
endif()
find_program(GEORIENT_BASH bash REQUIRED)

# Assertions on the JSON report and on `apply --to geodetic` output (no python3 needed).
add_executable(cli_check cli_check.cpp)
target_link_libraries(cli_check PRIVATE nlohmann_json::nlohmann_json georient_warnings)

set(_bin $<TARGET_FILE:georient_cli>)
set(_expect ${GEORIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(_src ${CMAKE_CURRENT_SOURCE_DIR})
set(_bad ${CMAKE_CURRENT_SOURCE_DIR}/bad)
set(_good ${CMAKE_CURRENT_SOURCE_DIR}/good)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)  # make_inputs.sh output
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)      # outputs of the runs
set(_sample ${PROJECT_SOURCE_DIR}/sample_data)

# Fixture: generated inputs and an empty work directory.
add_test(NAME cli.setup COMMAND ${GEORIENT_BASH} -c
  "rm -rf '${_work}' && mkdir -p '${_work}/same_file' '${_work}/apply_cloud' && cp '${_sample}/model_cloud.ply' '${_work}/same_file/in.ply' && '${_src}/make_inputs.sh' '${_gen}'")
set_tests_properties(cli.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_inputs)

# cli_case(NAME [SETUP fixture] [REQUIRES fixture...] ARGS expect.sh-arguments...)
function(cli_case name)
  cmake_parse_arguments(C "" "SETUP" "REQUIRES;ARGS" ${ARGN})
  add_test(NAME cli.${name} COMMAND ${_expect} ${C_ARGS})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 30
    FIXTURES_REQUIRED "cli_inputs;${C_REQUIRES}")
  if(C_SETUP)
    set_tests_properties(cli.${name} PROPERTIES FIXTURES_SETUP ${C_SETUP})
  endif()
endfunction()

# ---------------------------------------------------------------------------------------------
# Help, version, usage
cli_case(help ARGS --exit 0 --stdout "solve" --stdout "apply" --stdout "Exit codes: 0 ok, 1 bad input, 2 usage, 3"
  -- ${_bin} --help)
cli_case(version ARGS --exit 0 --stdout "^georient ${PROJECT_VERSION}$" -- ${_bin} --version)
cli_case(solve_help ARGS --exit 0 --stdout "--model-frame" --stdout "--control-frame"
  --stdout "--fit-frame" --stdout "--kind" --stdout "--method" --stdout "--scale"
  --stdout "--weights" --stdout "--check" --stdout "--json" --stdout "--transform-out"
  --stdout "--quiet" --stdout "arun_svd" -- ${_bin} solve --help)
cli_case(apply_help ARGS --exit 0 --stdout "transform" --stdout "input" --stdout "output"
  --stdout "--to" --stdout "--input-type" -- ${_bin} apply --help)
cli_case(usage.no_subcommand ARGS --exit 2 --stderr "subcommand" -- ${_bin})
cli_case(usage.unknown_subcommand ARGS --exit 2 --stderr "A subcommand is required" -- ${_bin} frobnicate)
cli_case(usage.missing_control ARGS --exit 2 --stderr "control" -- ${_bin} solve ${_good}/model.csv)
cli_case(usage.unknown_option ARGS --exit 2 --stderr "--frobnicate"
  -- ${_bin} solve ${_good}/model.csv ${_good}/control.csv --frobnicate)

# ---------------------------------------------------------------------------------------------
# The sample job through the binary: geodetic, UTM 32N and ECEF control of the same survey.
# Truth (sample_data/README.md): s = 23.5; GCP07 carries a 0.28 m blunder.
foreach(frame geodetic utm32n ecef)
  if(frame STREQUAL "geodetic")
    set(_cf geodetic)
  elseif(frame STREQUAL "utm32n")
    set(_cf utm:32N)
  else()
    set(_cf ecef)
  endif()
  set(_out ${_work}/sample_${frame})
  cli_case(sample.${frame}.solve SETUP cli_sample_${frame}
    ARGS --exit 0 --stdout "status +ok" --stdout "GCP07" --stdout "largest residual: GCP07"
    --file-regex ${_out}.report.json "\"georient_report\": 2"
    --file-regex ${_out}.transform.json "\"georient_transform\": 1"
    -- ${_bin} solve ${_sample}/model.csv ${_sample}/control_${frame}.csv --control-frame ${_cf}
    --check CP1,CP2,CP3 --json ${_out}.report.json --transform-out ${_out}.transform.json)
  add_test(NAME cli.sample.${frame}.report
    COMMAND cli_check report ${_out}.report.json --scale 23.5 --ppm 50 --largest GCP07
    --check CP1,CP2,CP3)
  set_tests_properties(cli.sample.${frame}.report PROPERTIES LABELS cli
    FIXTURES_REQUIRED "cli_inputs;cli_sample_${frame}")
  # The transform reproduces the surveyed check points (never used in the fit) within 5 cm.
  cli_case(sample.${frame}.apply_model REQUIRES cli_sample_${frame} SETUP cli_applied_${frame}
    ARGS --exit 0 --stdout "15 points" --file-regex ${_out}.applied.csv "^id,lat,lon,h$"
    -- ${_bin} apply ${_out}.transform.json ${_sample}/model.csv ${_out}.applied.csv --to geodetic)
  add_test(NAME cli.sample.${frame}.check_points
    COMMAND cli_check geodetic ${_out}.applied.csv ${_sample}/control_geodetic.csv 0.05
    CP1 CP2 CP3)
  set_tests_properties(cli.sample.${frame}.check_points PROPERTIES LABELS cli
    FIXTURES_REQUIRED "cli_inputs;cli_applied_${frame}")
endforeach()
set(_tf ${_work}/sample_geodetic.transform.json)
cli_case(sample.apply_cloud REQUIRES cli_sample_geodetic
  ARGS --exit 0 --stdout "400 points" --no-temp ${_work}/apply_cloud
  --file-regex ${_work}/apply_cloud/cloud_utm32n.ply "^element vertex 400$"
  --file-regex ${_work}/apply_cloud/cloud_utm32n.ply "^property double x$"
  --file-regex ${_work}/apply_cloud/cloud_utm32n.ply "^46[0-9]{4}[.0-9]* 521[0-9]{4}[.0-9]* 4[0-9]{2}[.0-9]* 121 141 90$"
  -- ${_bin} apply ${_tf} ${_sample}/model_cloud.ply ${_work}/apply_cloud/cloud_utm32n.ply --to utm:32N)

# ---------------------------------------------------------------------------------------------
# The corpus of malformed and hostile inputs. Every case checks the exit code and a message
# that names the file, the line (text files) and the cause; and that a failed run leaves no
# output: a previous transform / output file stays byte-identical, no temporary remains.

# cli_bad_solve(NAME MODEL CONTROL EXIT REGEX [solve options...])
function(cli_bad_solve name model control code regex)
  set(_d ${_work}/bad.${name})
  set(_extra)
  if(code EQUAL 1 OR code EQUAL 2)
    list(APPEND _extra --no-file ${_d}/report.json)  # nothing is written for bad input/usage
  endif()
  cli_case(bad.${name} ARGS --exit ${code} --stderr "${regex}" --unchanged ${_d}/transform.json
    ${_extra} --no-temp ${_d}
    -- ${_bin} solve ${model} ${control} ${ARGN} --json ${_d}/report.json
    --transform-out ${_d}/transform.json)
endfunction()
# cli_bad_apply(NAME TRANSFORM INPUT EXIT REGEX [apply options...]); OUTPUT keeps INPUT's suffix.
function(cli_bad_apply name transform input code regex)
  set(_d ${_work}/bad.${name})
  get_filename_component(_ext ${input} LAST_EXT)
  cli_case(bad.${name} ARGS --exit ${code} --stderr "${regex}" --unchanged ${_d}/out${_ext}
    --no-temp ${_d} -- ${_bin} apply ${transform} ${input} ${_d}/out${_ext} ${ARGN})
endfunction()
set(_m ${_good}/model.csv)
set(_c ${_good}/control.csv)

# Coordinate files (the control slot unless named model_*).
cli_bad_solve(empty ${_m} ${_bad}/empty.csv 1 [=[empty\.csv: empty file, no data records]=])
cli_bad_solve(comments_only ${_m} ${_bad}/comments_only.csv 1
  [=[comments_only\.csv: no data records]=])
cli_bad_solve(header_only ${_m} ${_bad}/header_only.csv 1
  [=[header_only\.csv:1: header only, no data records]=])
cli_bad_solve(wrong_column_count ${_m} ${_bad}/wrong_column_count.csv 1
  [=[wrong_column_count\.csv:3: 3 columns, expected 4]=])
cli_bad_solve(text_in_number ${_m} ${_bad}/text_in_number.csv 1
  [=[text_in_number\.csv:3: column 3 \("12\.5x"\): not a number]=])
cli_bad_solve(nan ${_m} ${_bad}/nan.csv 1 [=[nan\.csv:3: column 4 \("nan"\): not a finite number]=])
cli_bad_solve(inf ${_m} ${_bad}/inf.csv 1 [=[inf\.csv:4: column 2 \("inf"\): not a finite number]=])
cli_bad_solve(overflow_1e400 ${_m} ${_bad}/overflow_1e400.csv 1
  [=[overflow_1e400\.csv:3: column 2 \("1e400"\): out of the range of a double]=])
cli_bad_solve(duplicate_id ${_m} ${_bad}/duplicate_id.csv 1
  [=[duplicate_id\.csv:5: duplicate point id "P2" \(first on line 3\)]=])
cli_bad_solve(empty_id ${_m} ${_bad}/empty_id.csv 1 [=[empty_id\.csv:3: column 1 \(""\): empty point id]=])
cli_bad_solve(mixed_delimiters ${_m} ${_bad}/mixed_delimiters.csv 1
  [=[mixed_delimiters\.csv:3: mixed delimiters: '.' in column 1 \("P2.120.200.302"\) \(the file is ','-delimited, detected on line 1\)]=])
cli_bad_solve(unterminated_quote ${_m} ${_bad}/unterminated_quote.csv 1
  [=[unterminated_quote\.csv:3: column 1: unterminated quoted field]=])
cli_bad_solve(unknown_header_column ${_m} ${_bad}/unknown_header_column.csv 1
  [=[unknown_header_column\.csv:1: column 5 \("colour"\): unknown column name]=])
cli_bad_solve(negative_sigma ${_m} ${_bad}/negative_sigma.csv 1
  [=[negative_sigma\.csv:3: column 6 \("-0\.01"\): standard deviation must be positive]=])
cli_bad_solve(correlation_out_of_range ${_m} ${_bad}/correlation_out_of_range.csv 1
  [=[correlation_out_of_range\.csv:3: column 8 \("1\.5"\): correlation outside \(-1, 1\)]=])
cli_bad_solve(nul_byte ${_m} ${_gen}/nul_byte.csv 1 [=[nul_byte\.csv:3: NUL byte]=])
cli_bad_solve(non_utf8_id ${_m} ${_gen}/non_utf8_id.csv 1
  [=[non_utf8_id\.csv:3: column 1: point id is not valid UTF-8 \(byte 0xFF]=])
cli_bad_solve(latin1_id ${_m} ${_gen}/latin1_id.csv 1
  [=[latin1_id\.csv:3: column 1: point id is not valid UTF-8 \(byte 0xE9]=])
cli_bad_solve(line_10mb ${_m} ${_gen}/line_10mb.csv 1
  [=[line_10mb\.csv:2: line longer than 1048576 bytes]=])
cli_bad_solve(latitude_91 ${_m} ${_bad}/latitude_91.csv 1
  [=[latitude_91\.csv:4: column 2 \("91\.0"\): latitude outside \[-90, 90\]]=]
  --control-frame geodetic)
cli_bad_solve(wrong_hemisphere ${_m} ${_bad}/wrong_hemisphere.csv 1
  [=[wrong_hemisphere\.csv:3: column 3 \("8\.5N"\): hemisphere N/S in the longitude column]=]
  --control-frame geodetic)
# The cause is right, but the message names neither the file nor the line: BUG (reported).
cli_bad_solve(utm_out_of_range.cause ${_m} ${_bad}/utm_out_of_range.csv 1
  [=[easting 2461594\.3 m outside \[0, 1000000\] m of UTM zone 32N]=] --control-frame utm:32N)
cli_bad_solve(utm_out_of_range ${_m} ${_bad}/utm_out_of_range.csv 1
  [=[utm_out_of_range\.csv:4: .*easting 2461594\.3 m outside]=] --control-frame utm:32N)
cli_bad_solve(model_nan ${_bad}/nan.csv ${_c} 1 [=[nan\.csv:3: column 4 \("nan"\)]=])
cli_bad_solve(nonexistent_input ${_m} ${_good}/no_such_file.csv 1
  [=[no_such_file\.csv: cannot open: No such file or directory]=])
cli_bad_solve(weights_sigma_without_sigmas ${_m} ${_c} 1
  [=[control\.csv:3: point 'P1' has no standard deviations, but --weights sigma needs them]=]
  --weights sigma)

# Id matching: ids in one file only are listed, not an error ...
cli_case(bad.ids_only_in_one ARGS --exit 0 --stdout [=[not in control \(1, unused\): P6]=]
  --stdout [=[not in model \(2, unused\): X1 X2]=] --stdout "status +ok"
  -- ${_bin} solve ${_m} ${_bad}/ids_only_in_one.csv)
# ... unless fewer than 3 common points remain: exit 3, the report says why, no transform file.
cli_bad_solve(too_few_common ${_m} ${_bad}/too_few_common.csv 3
  [=[cannot determine the transform: too_few_points: 2 points]=])
cli_case(bad.too_few_common.listed ARGS --exit 3 --stdout [=[not in model \(1, unused\): Q9]=]
  --stdout [=[not in control \(4, unused\): P3 P4 P5 P6]=]
  --file-regex ${_work}/too_few_common.report.json [=["status": "too_few_points"]=]
  -- ${_bin} solve ${_m} ${_bad}/too_few_common.csv --json ${_work}/too_few_common.report.json)
cli_bad_solve(all_identical ${_m} ${_bad}/all_identical.csv 3
  [=[cannot determine the transform: coincident: all target points coincide]=])
cli_bad_solve(collinear ${_m} ${_bad}/collinear.csv 3
  [=[cannot determine the transform: collinear: target points are collinear]=])
cli_bad_solve(check_leaves_too_few ${_m} ${_c} 3 [=[too_few_points: 2 points]=] --check P1,P2,P3,P4)
cli_bad_solve(check_id_in_one_file ${_m} ${_bad}/ids_only_in_one.csv 2
  [=[check point 'X1' is not in both files \(.*model\.csv: missing, .*ids_only_in_one\.csv: present\)]=]
  --check X1)

# Output paths.
cli_case(bad.json_dir_missing ARGS --exit 1 --no-file ${_work}/no_such_dir
  --stderr [=[cannot create temporary .* for ".*/no_such_dir/report\.json": No such file or directory]=]
  -- ${_bin} solve ${_m} ${_c} --json ${_work}/no_such_dir/report.json)
cli_case(bad.transform_dir_missing ARGS --exit 1
  --stderr [=[for ".*/no_such_dir/t\.json": No such file or directory]=]
  -- ${_bin} solve ${_m} ${_c} --transform-out ${_work}/no_such_dir/t.json)
# A failed --transform-out must not leave the --json report of the same run behind (all or none).
cli_case(bad.partial_outputs ARGS --exit 1 --no-file ${_work}/partial.report.json
  -- ${_bin} solve ${_m} ${_c} --json ${_work}/partial.report.json
  --transform-out ${_work}/no_such_dir/t.json)

# Usage errors (exit 2): frames, methods and kinds are options.
cli_bad_solve(usage.utm_zone_61 ${_m} ${_c} 2
  [=[usage: --control-frame: frame 'utm:61N': UTM zone 61 outside 1\.\.60]=] --control-frame utm:61N)
cli_bad_solve(usage.enu_latitude_91 ${_m} ${_c} 2
  [=[usage: --model-frame: frame 'enu:91,8,400': ENU origin latitude 91 outside]=]
  --model-frame enu:91,8,400)
cli_bad_solve(usage.unknown_method ${_m} ${_c} 2 [=[usage: --method: unknown method 'foo' \(arun_svd,]=]
  --method foo)
cli_bad_solve(usage.unknown_kind ${_m} ${_c} 2
  [=[usage: --kind: unknown value 'foo' \(rigid, similarity, affine, site4, site5, translation\)]=] --kind foo)
cli_bad_solve(usage.unknown_fit_frame ${_m} ${_c} 2 [=[usage: --fit-frame: unknown value 'foo']=]
  --fit-frame foo)
cli_bad_solve(usage.unknown_scale ${_m} ${_c} 2 [=[usage: --scale: unknown value 'foo']=] --scale foo)
cli_bad_solve(usage.unknown_weights ${_m} ${_c} 2 [=[usage: --weights: unknown value 'foo']=]
  --weights foo)
cli_bad_solve(usage.affine_with_arun ${_m} ${_c} 2
  [=[usage: --kind affine needs --method affine, not arun_svd]=] --kind affine --method arun_svd)
cli_bad_solve(usage.method_affine_similarity ${_m} ${_c} 2
  [=[usage: --method affine gives an affine transform: use --kind affine]=] --method affine)
cli_bad_solve(usage.fit_enu_local_control ${_m} ${_c} 2
  [=[usage: --fit-frame enu needs Earth-tied control]=] --fit-frame enu)

# Transform files for apply.
cli_bad_apply(transform_not_orthonormal ${_bad}/transform_not_orthonormal.json ${_m} 1
  [=[transform_not_orthonormal\.json: key "rotation": not orthonormal: max \|R\^T R - I\| = 0\.001]=])
cli_bad_apply(transform_missing_key ${_bad}/transform_missing_rotation.json ${_m} 1
  [=[transform_missing_rotation\.json: key "rotation": missing]=])
cli_bad_apply(transform_syntax_error ${_bad}/transform_syntax_error.json ${_m} 1
  [=[transform_syntax_error\.json:3:30: JSON syntax error]=])
cli_bad_apply(transform_reflection_undeclared ${_bad}/transform_reflection_undeclared.json ${_m} 1
  [=[transform_reflection_undeclared\.json: key "rotation": det R = -1 .*"reflection": true]=])
cli_bad_apply(transform_zero_scale ${_bad}/transform_zero_scale.json ${_m} 1
  [=[transform_zero_scale\.json: key "scale": must be > 0, got 0]=])
cli_bad_apply(transform_overflow ${_bad}/transform_overflow.json ${_m} 1
  [=[transform_overflow\.json:3:24: number 1e999 is not a finite double]=])
cli_bad_apply(transform_wrong_type ${_bad}/transform_wrong_type.json ${_m} 1
  [=[transform_wrong_type\.json: key "rotation"\[1\]\[2\]: expected a number, got string]=])
cli_bad_apply(transform_version_2 ${_bad}/transform_version_2.json ${_m} 1
  [=[transform_version_2\.json: key "georient_transform": unsupported version 2]=])
cli_bad_apply(transform_empty ${_bad}/transform_empty.json ${_m} 1
  [=[transform_empty\.json:1:1: JSON syntax error]=])
cli_bad_apply(transform_bad_frame ${_bad}/transform_bad_frame.json ${_m} 1
  [=[transform_bad_frame\.json: key "target_frame": frame 'utm:61N': UTM zone 61 outside 1\.\.60]=])
cli_bad_apply(transform_nonexistent ${_good}/no_such_transform.json ${_m} 1
  [=[no_such_transform\.json: cannot open: No such file or directory]=])

# Inputs and options of apply.
set(_tl ${_good}/transform_local.json)
cli_bad_apply(cloud_truncated_binary ${_tl} ${_gen}/truncated_binary.ply 1
  [=[truncated_binary\.ply: truncated: vertex 41 of 100 \(byte offset 1104, file ends at 1120\)]=])
cli_bad_apply(cloud_truncated_ascii ${_tl} ${_bad}/cloud_ascii_truncated.ply 1
  [=[cloud_ascii_truncated\.ply: truncated: vertex 2 of 3]=])
cli_bad_apply(cloud_bad_number ${_tl} ${_bad}/cloud_ascii_bad_number.ply 1
  [=[cloud_ascii_bad_number\.ply:9: column 3 \("6x"\): not a number]=])
cli_bad_apply(cloud_int64 ${_tl} ${_bad}/cloud_int64.ply 1
  [=[cloud_int64\.ply: property "z" has unsupported type "int64" \(header line 6\)]=])
cli_bad_apply(cloud_list_property ${_tl} ${_bad}/cloud_list_property.ply 1
  [=[cloud_list_property\.ply: list property "z" in element vertex is not supported]=])
cli_bad_apply(cloud_short_line ${_tl} ${_bad}/cloud_short_line.xyz 1
  [=[cloud_short_line\.xyz:3: 2 columns, expected at least 3]=])
cli_bad_apply(cloud_text_bad_number ${_tl} ${_bad}/cloud_text_bad_number.xyz 1
  [=[cloud_text_bad_number\.xyz:2: column 3 \("abc"\): not a number]=])
cli_bad_apply(coordinates_nan ${_tl} ${_bad}/nan.csv 1 [=[nan\.csv:3: column 4 \("nan"\)]=])
cli_bad_apply(input_nonexistent ${_tl} ${_good}/no_such_cloud.ply 1
  [=[no_such_cloud\.ply: cannot open: No such file or directory]=])
cli_bad_apply(usage.to_utm_zone_61 ${_tl} ${_m} 2 [=[usage: --to: frame 'utm:61N': UTM zone 61]=]
  --to utm:61N)
cli_bad_apply(usage.input_type ${_tl} ${_m} 2 [=[usage: --input-type: unknown value 'foo']=]
  --input-type foo)
cli_bad_apply(local_to_geodetic ${_tl} ${_m} 1
  [=[cannot convert from the fit frame 'local' to 'geodetic:wgs84': a local frame has no geodetic]=]
  --to geodetic)
cli_case(bad.apply_output_dir_missing ARGS --exit 1
  --stderr [=[for ".*/no_such_dir/out\.ply": No such file or directory]=]
  -- ${_bin} apply ${_tl} ${_sample}/model_cloud.ply ${_work}/no_such_dir/out.ply)
# The same file under two spellings (a copy in the work directory, never sample_data): the input
# must not be overwritten: a usage error (exit 2) before anything is read (outputs.cmake has more).
cli_case(bad.apply_same_file ARGS --exit 2 --keep ${_work}/same_file/in.ply
  --stderr [=[the output '.*in\.ply' is the same file as the input]=]
  -- ${_bin} apply ${_tl} ${_work}/same_file/in.ply ${_work}/same_file/./in.ply)
cli_case(bad.apply_same_path ARGS --exit 2 --keep ${_work}/same_file/in.ply
  --stderr [=[the output '.*same_file/in\.ply' is the same file as the input]=]
  -- ${_bin} apply ${_tl} ${_work}/same_file/in.ply ${_work}/same_file/in.ply)

# ---------------------------------------------------------------------------------------------
# Interrupted runs: apply on a 2 M point cloud over an existing output, stopped mid-write.
foreach(sig KILL TERM INT)
  add_test(NAME cli.interrupt.${sig}
    COMMAND ${GEORIENT_BASH} ${_src}/interrupt.sh ${_bin} ${_tl} ${_gen}/big_2m.ply ${_work} ${sig})
  set_tests_properties(cli.interrupt.${sig} PROPERTIES LABELS cli TIMEOUT 30
    FIXTURES_REQUIRED cli_inputs RUN_SERIAL TRUE)
endforeach()
# Every terminating signal removes the temporary (atomic_file.hpp's remove_pending_temporaries;
# issue 13 item 12); SIGXFSZ is ignored instead (outputs.cmake, outputs.file_size_limit).
foreach(sig TERM INT HUP QUIT PIPE USR1 USR2 ALRM)
  add_test(NAME cli.interrupt.${sig}.cleanup
    COMMAND ${GEORIENT_BASH} ${_src}/interrupt.sh ${_bin} ${_tl} ${_gen}/big_2m.ply
    ${_work}/cleanup ${sig} --require-cleanup)
  set_tests_properties(cli.interrupt.${sig}.cleanup PROPERTIES LABELS cli TIMEOUT 30
    FIXTURES_REQUIRED cli_inputs RUN_SERIAL TRUE)
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/icp.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/snooping.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/report.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/apply_formats.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/outputs.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/survey_files.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/poses.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/solve_memory.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/crs.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/vocab.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/accuracy.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/control_types.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/transform.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/batch_cluster.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/las.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/reliability.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/survey.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/partial.cmake)
