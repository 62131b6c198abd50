# Coordinate reference systems through PROJ (issue 16): known answers from cs2cs/cct (crs.sh),
# refusals of missing grids and ballpark-only routes, the same CRS strings in apply and batch.
set(_crs ${_work}/crs)
add_test(NAME cli.crs.setup COMMAND ${GEORIENT_BASH} ${_src}/crs.sh ${_bin} ${_crs} gen)
set_tests_properties(cli.crs.setup PROPERTIES LABELS cli FIXTURES_SETUP cli_crs
  FIXTURES_REQUIRED cli_inputs)
# solve (RMS < 1 mm), apply vs cs2cs (1 mm), the report's pipeline through cct vs apply (1 mm);
# bng also apply --to EPSG:4979 through the OSGB36 -> WGS 84 Helmert vs the truth.
foreach(_case utm_egm96 stateplane northing bng)
  add_test(NAME cli.crs.${_case} COMMAND ${GEORIENT_BASH} ${_src}/crs.sh ${_bin} ${_crs} ${_case})
  set_tests_properties(cli.crs.${_case} PROPERTIES LABELS cli TIMEOUT 60
    FIXTURES_REQUIRED "cli_inputs;cli_crs" FIXTURES_SETUP cli_crs_${_case})
endforeach()

# A missing geoid grid (PROJ_DATA holds proj.db only): exit 1 naming the grid and --grid-dir;
# --grid-dir with a directory holding just the grid then solves (proj.db still from PROJ_DATA).
cli_case(crs.missing_grid REQUIRES cli_crs ARGS --exit 1
  --stderr "needs grid us_nga_egm96_15.tif" --stderr "--grid-dir" --stderr "PROJ_DATA"
  --no-file ${_crs}/missing_grid.json
  -- env PROJ_DATA=${_crs}/nogrids ${_bin} solve ${_crs}/utm_egm96.model.csv
  ${_crs}/utm_egm96.control.csv --control-frame EPSG:32632+5773 --json ${_crs}/missing_grid.json)
cli_case(crs.grid_dir REQUIRES cli_crs ARGS --exit 0 --stdout "EGM96 height"
  --stdout "vgridshift"
  -- env PROJ_DATA=${_crs}/nogrids ${_bin} solve ${_crs}/utm_egm96.model.csv
  ${_crs}/utm_egm96.control.csv --control-frame EPSG:32632+5773 --grid-dir ${_crs}/onlygrid)
cli_case(crs.grid_dir_not_a_directory REQUIRES cli_crs ARGS --exit 2
  --stderr "--grid-dir .*: not a directory"
  -- ${_bin} solve ${_crs}/utm_egm96.model.csv ${_crs}/utm_egm96.control.csv
  --control-frame EPSG:32632+5773 --grid-dir ${_crs}/utm_egm96.truth)
# PROJ 9.1's cs2cs maps EPSG:4979 -> EPSG:2056+5729 through a ballpark (~170 m off, no geoid)
# when the Swiss geoid is missing: georient refuses and writes nothing.
cli_case(crs.swiss_geoid_missing REQUIRES cli_crs_utm_egm96 ARGS --exit 1
  --stderr "ch_swisstopo_chgeo2004_ETRS89_LHN95.tif" --no-file ${_crs}/swiss.csv
  -- ${_bin} apply ${_crs}/utm_egm96.transform.json ${_crs}/utm_egm96.model.csv ${_crs}/swiss.csv
  --to EPSG:2056+5729)
# A CRS without a datum (an ellipsoid only): PROJ has only a ballpark from WGS 84.
cli_case(crs.ballpark_only REQUIRES cli_crs_utm_egm96 ARGS --exit 1
  --stderr "other than a ballpark one" --no-file ${_crs}/ballpark.csv
  -- ${_bin} apply ${_crs}/utm_egm96.transform.json ${_crs}/utm_egm96.model.csv
  ${_crs}/ballpark.csv --to "+proj=utm +zone=32 +ellps=GRS80")
# apply --to another CRS of the same datum, and to WGS 84 geographic (degrees, lat first).
cli_case(crs.apply_to_geographic REQUIRES cli_crs_utm_egm96 ARGS --exit 0
  --stdout "WGS 84 \\(EPSG:4979\\)" --file-regex ${_crs}/geo.csv "^id,lat,lon,h"
  --file-regex ${_crs}/geo.csv "P1,47\\.(2|1999999)"
  -- ${_bin} apply ${_crs}/utm_egm96.transform.json ${_crs}/utm_egm96.model.csv ${_crs}/geo.csv
  --to EPSG:4979)
# --fit-frame control is refused for a CRS (no grid fit with scale factor and geoid).
cli_case(crs.fit_frame_control REQUIRES cli_crs ARGS --exit 1
  --stderr "--fit-frame control is not available for the CRS" --stderr "--fit-frame enu"
  -- ${_bin} solve ${_crs}/utm_egm96.model.csv ${_crs}/utm_egm96.control.csv
  --control-frame EPSG:32632+5773 --fit-frame control)
cli_case(crs.unknown_code REQUIRES cli_crs ARGS --exit 2 --stderr "--control-frame: .*EPSG:99999"
  -- ${_bin} solve ${_crs}/utm_egm96.model.csv ${_crs}/utm_egm96.control.csv
  --control-frame EPSG:99999)
cli_case(crs.vertical_only REQUIRES cli_crs ARGS --exit 2 --stderr "no geodetic datum"
  -- ${_bin} solve ${_crs}/utm_egm96.model.csv ${_crs}/utm_egm96.control.csv
  --control-frame EPSG:5773)
# WKT from a file (@FILE); the transform file is self-contained (PROJJSON) and applies.
cli_case(crs.wkt_file SETUP cli_crs_wkt REQUIRES cli_crs ARGS --exit 0
  --stdout "NZGD2000 / New Zealand Transverse Mercator 2000"
  --file-regex ${_crs}/wkt.transform.json "\"target_frame\": \"\\{"
  -- ${_bin} solve ${_crs}/northing.model.csv ${_crs}/northing.control.csv
  --control-frame @${_crs}/nztm.wkt --transform-out ${_crs}/wkt.transform.json)
cli_case(crs.wkt_file_apply REQUIRES cli_crs_wkt ARGS --exit 0
  --file-regex ${_crs}/wkt.apply.csv "^id,n,e,h"
  --file-regex ${_crs}/wkt.apply.csv "P1,54275(2[01]|19)"
  -- ${_bin} apply ${_crs}/wkt.transform.json ${_crs}/northing.model.csv ${_crs}/wkt.apply.csv
  --to EPSG:2193)
# The batch manifest takes the same CRS strings.
cli_case(crs.batch REQUIRES cli_crs ARGS --exit 0 --stdout "2 jobs: 2 solved, 0 undetermined, 0 error"
  -- ${_bin} batch ${_crs}/manifest.csv --quiet)
# A stated accuracy (EGM96: 1 m) worse than the control's sigmas is a warning in the report.
cli_case(crs.accuracy_warning REQUIRES cli_crs ARGS --exit 0
  --stderr "stated accuracy of 1 m, worse than the control's sigmas \\(smallest 0\\.01 m\\)"
  -- ${_bin} solve ${_crs}/utm_egm96.model.csv ${_crs}/utm_egm96.control.csv
  --control-frame EPSG:32632+5773 --refine --sigma 0.01)
