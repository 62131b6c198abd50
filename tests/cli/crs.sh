#!/usr/bin/env bash
# CRS frames end to end (issue 16), with known answers from PROJ's own cs2cs and cct (proj-bin):
#
#   crs.sh GEORIENT WORKDIR gen                 the inputs of every case (and a PROJ_DATA copy
#                                               holding proj.db but no grid)
#   crs.sh GEORIENT WORKDIR CASE                solve, apply and cct for one case:
#     utm_egm96   EPSG:32632+5773  UTM 32N + EGM96 heights (geoid grid)
#     stateplane  EPSG:2263        NY Long Island, US survey feet
#     northing    EPSG:2193        NZTM 2000, northing first (read through a header N,E,h)
#     bng         EPSG:27700       OSGB36 / British National Grid: control made from WGS 84 by
#                                  the 7-parameter Helmert; apply --to EPSG:4979 goes back
#                                  through PROJ's datum change
#
# Truth: 8 points of a ~2 km block, WGS 84 geographic 3-D. The control is cs2cs's conversion
# of the truth into the CRS (--3d --no-ballpark); the model is the truth's ECEF, rotated by 30
# degrees about z and scaled by 2 (an exact similarity). So every check is a tolerance on
# georient's CRS handling against PROJ's tools:
#   1. solve: RMS of the residuals < 1 mm;
#   2. apply (model -> control CRS) reproduces cs2cs's control coordinates to 1 mm;
#   3. the report's PROJ pipeline run through cct reproduces georient's apply to 1 mm;
#   4. (bng) apply --to EPSG:4979 reproduces the WGS 84 truth to 1 mm (1e-8 degrees).
set -euo pipefail
bin=$1 work=$2 what=$3
mkdir -p "$work"
cd "$work"

fail() {
  echo "FAIL ($what): $*" >&2
  exit 1
}

# case -> CRS, lat0, lon0, h0, length unit of the horizontal axes in metres
params() {
  case $1 in
    utm_egm96) echo "EPSG:32632+5773 47.2 8.6 450 1" ;;
    stateplane) echo "EPSG:2263 40.8 -73.1 30 0.3048006096012192" ;;
    northing) echo "EPSG:2193 -41.29 174.78 20 1" ;;
    bng) echo "EPSG:27700 52.0 -1.5 100 1" ;;
    *) fail "unknown case $1" ;;
  esac
}

gen_case() {
  local name=$1 crs lat lon h unit
  read -r crs lat lon h unit <<<"$(params "$name")"
  awk -v a="$lat" -v b="$lon" -v h="$h" 'BEGIN {
    split("0 0.010 -0.008 0.005 -0.012 0.015 0.003 -0.004", dl, " ");
    split("0 0.012 -0.010 -0.014 0.007 0.003 -0.009 0.011", dn, " ");
    split("0 12.5 60 3.25 41 20 33 7", dh, " ");
    for (i = 1; i <= 8; i++) printf "P%d %.10f %.10f %.4f\n", i, a + dl[i], b + dn[i], h + dh[i] }' \
    >"$name.truth"
  cut -d' ' -f2- "$name.truth" | cs2cs -f %.6f EPSG:4979 EPSG:4978 >"$name.ecef"
  cut -d' ' -f2- "$name.truth" | cs2cs --3d --no-ballpark -f %.6f EPSG:4979 "$crs" >"$name.ctl"
  [ "$(wc -l <"$name.ctl")" -eq 8 ] || fail "cs2cs gave no control for $name"
  if grep -q inf "$name.ctl"; then fail "cs2cs cannot convert the truth of $name"; fi
  {
    [ "$name" = northing ] && echo "id,N,E,h"
    paste -d' ' <(cut -d' ' -f1 "$name.truth") "$name.ctl" | awk '{ print $1 "," $2 "," $3 "," $4 }'
  } >"$name.control.csv"
  paste -d' ' <(cut -d' ' -f1 "$name.truth") "$name.ecef" | awk '
    NR == 1 { x0 = $2; y0 = $3; z0 = $4 }
    { dx = $2 - x0; dy = $3 - y0; dz = $4 - z0; c = cos(0.5236); s = sin(0.5236);
      printf "%s,%.6f,%.6f,%.6f\n", $1, 2 * (c * dx + s * dy), 2 * (-s * dx + c * dy), 2 * dz }' \
    >"$name.model.csv"
}

# max |a - b| over the numeric columns 2..4 of two comma files (the first without a header),
# the horizontal columns scaled by $3 (metres per unit), the height by $4.
max_diff() {
  awk -F, -v hs="$3" -v vs="$4" 'NR == FNR { for (k = 2; k <= 4; k++) a[$1, k] = $k; next }
    /^#/ || /^id/ { next }
    { for (k = 2; k <= 4; k++) { d = $k - a[$1, k]; if (d < 0) d = -d; d *= (k < 4 ? hs : vs);
        if (d > m) m = d } ; n++ }
    END { if (n != 8) { print "missing points: " n; exit 1 } printf "%.6g\n", m }' "$1" "$2"
}

run_case() {
  local name=$1 crs lat lon h unit
  read -r crs lat lon h unit <<<"$(params "$name")"
  "$bin" solve "$name.model.csv" "$name.control.csv" --control-frame "$crs" \
    --json "$name.report.json" --transform-out "$name.transform.json" >"$name.solve.txt"
  grep -q "heights  control:" "$name.solve.txt" || fail "no height system in the text report"
  grep -q '"height_system"' "$name.report.json" || fail "no height system in the JSON report"
  grep -q '"pipeline"' "$name.report.json" || fail "no PROJ operation in the JSON report"
  local rms
  rms=$(grep -A3 '^RMS' "$name.solve.txt" | awk '$1 == "control" { print $8 }')
  awk -v r="$rms" 'BEGIN { exit !(r != "" && r + 0 < 0.001) }' || fail "3-D RMS $rms m >= 1 mm"
  # 2. apply into the control CRS (the transform's target) against cs2cs's control.
  "$bin" apply "$name.transform.json" "$name.model.csv" "$name.apply.csv" >"$name.apply.txt"
  local control=$name.control.csv
  if [ "$name" = northing ]; then
    tail -n +2 "$control" >"$name.control.noheader.csv"
    control=$name.control.noheader.csv
  fi
  local d
  d=$(max_diff "$control" "$name.apply.csv" "$unit" 1) || fail "apply: $d"
  awk -v d="$d" 'BEGIN { exit !(d < 0.001) }' || fail "apply differs from cs2cs by $d m"
  # 3. the exported pipeline through cct against georient's apply.
  local pipeline
  pipeline=$(sed -n 's/^  "proj_pipeline": "\(.*\)",$/\1/p' "$name.report.json")
  [ -n "$pipeline" ] || fail "no proj_pipeline in the JSON report"
  # shellcheck disable=SC2086  # the pipeline is PROJ's word list
  cut -d, -f2- "$name.model.csv" | tr , ' ' | cct -d 9 $pipeline |
    awk '{ printf "P%d,%s,%s,%s\n", NR, $1, $2, $3 }' >"$name.cct.csv"
  d=$(max_diff "$name.cct.csv" "$name.apply.csv" "$unit" 1) || fail "cct: $d"
  awk -v d="$d" 'BEGIN { exit !(d < 0.001) }' || fail "cct differs from apply by $d m"
  # 4. back to WGS 84 through the datum change.
  if [ "$name" = bng ]; then
    "$bin" apply "$name.transform.json" "$name.model.csv" "$name.wgs84.csv" --to EPSG:4979 \
      >"$name.wgs84.txt"
    grep -q "PROJ op ECEF (Ordnance Survey of Great Britain 1936) -> ECEF (World Geodetic System 1984)" \
      "$name.wgs84.txt" || fail "the datum change is not reported: $(cat "$name.wgs84.txt")"
    awk '{ print $1 "," $2 "," $3 "," $4 }' "$name.truth" >"$name.truth.csv"
    # 1e-8 degree is 1.1 mm of latitude: scale degrees by 111 km.
    d=$(max_diff "$name.truth.csv" "$name.wgs84.csv" 111000 1) || fail "wgs84: $d"
    awk -v d="$d" 'BEGIN { exit !(d < 0.0015) }' || fail "back to WGS 84: off by $d m"
  fi
  echo "$name: ok"
}

if [ "$what" = gen ]; then
  for c in utm_egm96 stateplane northing bng; do gen_case "$c"; done
  # PROJ_DATA without any grid: proj.db only (the missing-grid refusal).
  rm -rf nogrids && mkdir nogrids
  cp "$(dirname "$(command -v cs2cs)")/../share/proj/proj.db" nogrids/ 2>/dev/null ||
    cp /usr/share/proj/proj.db nogrids/
  # The EGM96 grid alone (for --grid-dir together with PROJ_DATA=nogrids).
  rm -rf onlygrid && mkdir onlygrid
  ln -s /usr/share/proj/egm96_15.gtx onlygrid/egm96_15.gtx
  # A batch manifest with the same CRS strings.
  printf 'id,model,control,control_frame\nutm,utm_egm96.model.csv,utm_egm96.control.csv,EPSG:32632+5773\nnz,northing.model.csv,northing.control.csv,EPSG:2193\n' \
    >manifest.csv
  projinfo -o WKT2:2019 -q EPSG:2193 >nztm.wkt
  exit 0
fi
run_case "$what"
