# Issue 13, "writing outputs" (items 9-15): devices and FIFOs written in place, '-' for standard
# output, outputs that are inputs or each other, all-or-none sets, signals, the batch lock and
# --resume's clean-up, mode/symlink/long names, the transform file's size limit and duplicate
# keys. docs/HARDENING.md ("Writing outputs") has the table of these cases. Included from
# CMakeLists.txt (the cli_case function, _bin/_work/_good/_bad/_gen/_sample come from there).
set(_o ${_work}/outputs_in)
set(_outputs_sh ${GEORIENT_BASH} ${_src}/outputs.sh)
add_test(NAME cli.outputs.setup COMMAND ${GEORIENT_BASH} -c
  "set -e; rm -rf '${_o}'; mkdir -p '${_o}'; cd '${_o}'; cp '${_good}/model.csv' '${_good}/control.csv' '${_good}/transform_local.json' .; ln -s control.csv control_link.csv; ln control.csv control_hard.csv; printf 'id,model,control\\nj1,model.csv,control.csv\\n' >m.csv; { printf '%1048577s' ''; cat transform_local.json; } >transform_1mib.json")
set_tests_properties(cli.outputs.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_outputs
  FIXTURES_REQUIRED cli_inputs)

# cli_outputs_case(NAME ARGS expect.sh-arguments...): a cli_case on the fixture above.
function(cli_outputs_case name)
  cli_case(outputs.${name} REQUIRES cli_outputs ${ARGN})
endfunction()

# Item 9: '-' is standard output; two outputs on it, and '-' where it cannot work, are refused.
cli_outputs_case(dash_twice ARGS --exit 2 --no-file ${_o}/t_dash.json
  --stderr [=[usage: --geojson '-' \(standard output\) and --json cannot both write standard output]=]
  -- ${_bin} solve ${_o}/model.csv ${_o}/control.csv --geojson - --json - --transform-out ${_o}/t_dash.json)
cli_outputs_case(apply_dash ARGS --exit 2 --stderr [=[usage: the output: '-' \(standard output\) is not supported here]=]
  -- ${_bin} apply ${_o}/transform_local.json ${_o}/model.csv -)
cli_outputs_case(summary_dash ARGS --exit 2 --stderr [=[usage: --summary: names two files]=]
  -- ${_bin} batch ${_o}/m.csv --summary -)
foreach(c fifo dash)
  add_test(NAME cli.outputs.${c} COMMAND ${_outputs_sh} ${c} ${_bin} ${_work} ${_good})
  set_tests_properties(cli.outputs.${c} PROPERTIES LABELS cli TIMEOUT 30 FIXTURES_REQUIRED cli_inputs)
endforeach()

# Item 10: an output that is an input (also through a symbolic or hard link), or another output.
cli_outputs_case(same.json_is_control ARGS --exit 2 --keep ${_o}/control.csv
  --stderr [=[usage: --json '.*control\.csv' is the same file as the control input]=]
  -- ${_bin} solve ${_o}/model.csv ${_o}/control.csv --json ${_o}/control.csv)
cli_outputs_case(same.json_via_symlink ARGS --exit 2 --keep ${_o}/control.csv
  --stderr [=[usage: --json '.*control_link\.csv' is the same file as the control input]=]
  -- ${_bin} solve ${_o}/model.csv ${_o}/control.csv --json ${_o}/control_link.csv)
cli_outputs_case(same.json_via_hard_link ARGS --exit 2 --keep ${_o}/control.csv
  --stderr [=[usage: --plot '.*control_hard\.csv' is the same file as the control input]=]
  -- ${_bin} solve ${_o}/model.csv ${_o}/control.csv --plot ${_o}/control_hard.csv)
cli_outputs_case(same.json_and_transform ARGS --exit 2 --no-file ${_o}/x.json
  --stderr [=[usage: --json '.*x\.json' and --transform-out '.*/\./x\.json' are the same file]=]
  -- ${_bin} solve ${_o}/model.csv ${_o}/control.csv --json ${_o}/x.json --transform-out ${_o}/./x.json)
cli_outputs_case(same.apply ARGS --exit 2 --keep ${_o}/model.csv
  --stderr [=[usage: the output '.*model\.csv' is the same file as the input]=]
  -- ${_bin} apply ${_o}/transform_local.json ${_o}/model.csv ${_o}/model.csv)
cli_outputs_case(same.apply_transform ARGS --exit 2 --keep ${_o}/transform_local.json
  --stderr [=[usage: the output '.*transform_local\.json' is the same file as the transform]=]
  -- ${_bin} apply ${_o}/transform_local.json ${_o}/model.csv ${_o}/transform_local.json)
cli_outputs_case(same.batch_summary ARGS --exit 2 --keep ${_o}/m.csv
  --stderr [=[usage: the summary '.*m\.csv' is the same file as the manifest]=]
  -- ${_bin} batch ${_o}/m.csv --summary ${_o}/m)
cli_outputs_case(same.icp ARGS --exit 2 --keep ${_work}/same_file/in.ply
  --stderr [=[usage: --transform-out '.*in\.ply' is the same file as the source cloud]=]
  -- ${_bin} icp ${_work}/same_file/in.ply ${_sample}/model_cloud.ply --transform-out ${_work}/same_file/in.ply)

# Item 11: all or none (a full disk: faults.sh; SIGTERM at any moment: outputs.sh interrupt_set).
# Items 9 and 11 on device nodes, which only exist in a private mount namespace (faults.sh).
foreach(c enospc dev_null dev_full)
  add_test(NAME cli.faults.${c} COMMAND ${GEORIENT_BASH} ${_src}/faults.sh ${c} ${_bin} ${_sample})
  set_tests_properties(cli.faults.${c} PROPERTIES LABELS cli TIMEOUT 30 SKIP_RETURN_CODE 77
    FIXTURES_REQUIRED cli_inputs)
endforeach()

# Item 12: the terminating signals are in CMakeLists.txt's interrupt loop; SIGXFSZ is ignored so
# that the write fails with EFBIG and is reported like a full disk.
cli_case(outputs.file_size_limit ARGS --exit 1 --unchanged ${_work}/outputs_xfsz/out.ply
  --no-temp ${_work}/outputs_xfsz --stderr [=[out\.ply.*File too large]=]
  -- ${GEORIENT_BASH} -c "ulimit -f 1000 && exec '${_bin}' apply '${_tl}' '${_gen}/big_2m.ply' '${_work}/outputs_xfsz/out.ply'")

# Items 11-15 that need several commands (outputs.sh): SIGTERM on a set of four outputs, the
# batch's SIGPIPE, lock and --resume; mode, owner, symbolic links, long names; an endless
# transform FIFO.
foreach(c interrupt_set batch_interrupt_pairs batch_sigpipe batch_lock resume_stale mode symlink long_name
    transform_fifo)
  add_test(NAME cli.outputs.${c} COMMAND ${_outputs_sh} ${c} ${_bin} ${_work} ${_good})
  set_tests_properties(cli.outputs.${c} PROPERTIES LABELS cli TIMEOUT 60 FIXTURES_REQUIRED cli_inputs)
endforeach()
set_tests_properties(cli.outputs.interrupt_set cli.outputs.batch_interrupt_pairs PROPERTIES RUN_SERIAL TRUE)

# Item 15: the transform file's size limit and duplicate keys.
cli_outputs_case(transform_too_large ARGS --exit 1 --no-file ${_o}/out_1mib.csv
  --stderr [=[transform_1mib\.json: larger than 1048576 bytes \(1 MiB\), the limit for a transform file]=]
  -- ${_bin} apply ${_o}/transform_1mib.json ${_o}/model.csv ${_o}/out_1mib.csv)
cli_bad_apply(transform_duplicate_key ${_bad}/transform_duplicate_key.json ${_good}/model.csv 1
  [=[transform_duplicate_key\.json:8:3: duplicate key "scale" \(first on line 5\)]=])
