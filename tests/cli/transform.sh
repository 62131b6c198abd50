#!/usr/bin/env bash
# `georient transform` outputs re-applied by independent tools (issue 17 item 4):
#
#   transform.sh GEORIENT WORKDIR gen        the inputs: the sample job solved in the UTM grid
#                                            (ENU fit folded away: target utm:32N) and into
#                                            EPSG:32632 (ENU fit frame: a pipeline), two local
#                                            similarities, a COLMAP text model, clouds for icp
#   transform.sh GEORIENT WORKDIR CASE       one check:
#     matrix     the 4x4 matrix applied by awk (target = M [p; 1], row-major) = apply, 1e-9 rel.;
#                apply of the matrix file itself = apply of the transform file, 1e-12
#     helmert    the +proj=helmert string through cct = apply, 1e-9 relative
#     affine     the +proj=affine string through cct = apply, 1e-9 relative
#     pipeline   the pipeline into EPSG:32632 through cct = apply, 1e-9 relative
#     sim3       the Sim3 file through `colmap model_transformer` = apply of the camera model:
#                points and poses, 1e-9 relative (exit 77, skipped, without colmap)
#     inverse    inverse then forward: the composed matrix is I to 1e-12, points to 1e-12
#     compose    compose A B = apply A, then apply B, 1e-12 relative
#     icp_init   icp --init the GCP fit (and a perturbed 4x4 matrix) reaches the true motion of
#                a cloud rotated by 60 degrees, 1e-9; from the identity it does not
# Relative means: the largest coordinate difference over the largest coordinate magnitude.
set -euo pipefail
bin=$1 work=$2 what=$3
src=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$work"
cd "$work"

fail() {
  echo "FAIL ($what): $*" >&2
  exit 1
}

# max_rel A B: the largest |a - b| over the largest |b| of whitespace-separated numeric files of
# the same shape (every numeric field compared; other fields must be equal).
max_rel() {
  paste -d'|' "$1" "$2" | awk -F'|' '{
      na = split($1, a, /[ ,]+/); nb = split($2, b, /[ ,]+/)
      if (na != nb) { print "shape differs at line " NR; bad = 1; exit }
      for (i = 1; i <= na; i++) {
        if (a[i] !~ /^[-+0-9.eE]+$/) { if (a[i] != b[i]) { print "field " a[i] " != " b[i]; bad = 1; exit } continue }
        d = a[i] - b[i]; if (d < 0) d = -d; if (d > m) m = d
        v = b[i] < 0 ? -b[i] : b[i]; if (v > big) big = v
      }
    } END { if (bad) exit 1; if (NR == 0) { print "empty"; exit 1 } printf "%.3e\n", m / (big > 1 ? big : 1) }'
}
# check_rel A B TOL LABEL
check_rel() {
  local d
  d=$(max_rel "$1" "$2") || fail "$4: $d"
  awk -v d="$d" -v t="$3" 'BEGIN { exit !(d <= t) }' || fail "$4: relative difference $d > $3"
  echo "$4: relative difference $d (tolerance $3)"
}
# xyz FILE.csv: the x y z of an id,x,y,z[,..] file without comments and header.
xyz() { grep -v '^#' "$1" | awk -F, 'NR > 1 || $2 ~ /^[-+0-9.]/ { print $2, $3, $4 }' | awk 'NF == 3'; }

if [ "$what" = gen ]; then
  # The sample job: the fit in the UTM grid maps straight into utm:32N (no conversion); into
  # EPSG:32632 it maps into ENU at the control centroid, then converts (a pipeline).
  "$bin" solve "$src/sample_data/model.csv" "$src/sample_data/control_utm32n.csv" \
    --control-frame utm:32N --fit-frame control --transform-out utm.json --quiet >/dev/null
  grep -v '^#' "$src/sample_data/control_utm32n.csv" | cut -d, -f1-4 >control_utm.csv
  "$bin" solve "$src/sample_data/model.csv" control_utm.csv --control-frame EPSG:32632 \
    --transform-out crs.json --quiet >/dev/null
  grep -v '^#' "$src/sample_data/model.csv" | cut -d, -f1-4 >model.csv
  # Two local similarities (rotations written with 17 digits by awk: orthonormal to 1e-16).
  awk 'BEGIN {
    pi = atan2(0, -1)
    for (k = 0; k < 2; k++) {
      o = (k ? -0.4 : 0.3); p = (k ? 0.25 : -0.2); q = (k ? 2.0 : 1.1); s = (k ? 0.75 : 3.5)
      co = cos(o); so = sin(o); cp = cos(p); sp = sin(p); cq = cos(q); sq = sin(q)
      # R = Rx(o) Ry(p) Rz(q)
      r11 = cp * cq; r12 = -cp * sq; r13 = sp
      r21 = co * sq + so * sp * cq; r22 = co * cq - so * sp * sq; r23 = -so * cp
      r31 = so * sq - co * sp * cq; r32 = so * cq + co * sp * sq; r33 = co * cp
      f = "local_" (k ? "b" : "a") ".json"
      printf "{\"georient_transform\": 1, \"kind\": \"similarity\", \"convention\": \"fit = s*R*source + t\",\n" > f
      printf " \"scale\": %.17g, \"rotation\": [[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]],\n", s, r11, r12, r13, r21, r22, r23, r31, r32, r33 > f
      printf " \"translation\": [%.17g, %.17g, %.17g], \"source_frame\": \"local\", \"target_frame\": \"local\"}\n", (k ? -40 : 120.5), (k ? 7 : -33.25), (k ? 1000 : 18) > f
    } }'
  # A small COLMAP text model: one camera, two posed images, three points.
  mkdir -p colmap
  printf '1 SIMPLE_PINHOLE 640 480 500 320 240\n' >colmap/cameras.txt
  printf '%s\n' '1 0.96592582628906831 0.25881904510252074 0 0 0.5 -1 3 1 a.jpg' \
    '100 100 1 150 120 3' '2 0.86602540378443865 0 0.5 0 -2 0.25 4 1 b.jpg' '300 200 2' \
    >colmap/images.txt
  printf '%s\n' '1 0.5 1.5 -2 255 0 0 0.5 1 0' '2 -1.25 0.75 3 0 255 0 0.4 2 0' \
    '3 2 -3 1.5 0 0 255 0.3 1 1' >colmap/points3D.txt
  # icp: a bumpy 20 x 20 surface and the same rotated by 60 degrees about z and shifted; four
  # GCPs (corners and centre) with the control 1 mm off the truth.
  awk 'BEGIN { for (i = 0; i < 20; i++) for (j = 0; j < 20; j++) {
    x = i * 0.1; y = j * 0.1; z = 0.3 * sin(3 * x) * cos(2 * y) + 0.05 * x * y;
    printf "%.12f %.12f %.12f\n", x, y, z } }' >icp_source.xyz
  awk 'BEGIN { a = 60 * atan2(0, -1) / 180; c = cos(a); s = sin(a) }
    { printf "%.12f %.12f %.12f\n", c * $1 - s * $2 + 5, s * $1 + c * $2 - 2, $3 + 0.5 }' \
    icp_source.xyz >icp_target.xyz
  awk 'BEGIN { print "id,x,y,z" } NR == 1 || NR == 20 || NR == 381 || NR == 400 || NR == 210 {
    printf "G%d,%s,%s,%s\n", NR, $1, $2, $3 }' icp_source.xyz >icp_model.csv
  awk 'BEGIN { print "id,x,y,z"; k = 0 } NR == 1 || NR == 20 || NR == 381 || NR == 400 || NR == 210 {
    e = (k++ % 2 ? 0.001 : -0.001); printf "G%d,%.12f,%.12f,%.12f\n", NR, $1 + e, $2 - e, $3 + e }' \
    icp_target.xyz >icp_control.csv
  "$bin" solve icp_model.csv icp_control.csv --kind rigid --transform-out icp_gcp.json \
    --quiet >/dev/null
  echo "gen: ok"
  exit 0
fi

case "$what" in
  matrix)
    "$bin" transform utm.json --matrix-out utm.matrix.txt >/dev/null
    [ "$(grep -c . utm.matrix.txt)" = 4 ] || fail "not 4 lines"
    [ "$(sed -n 4p utm.matrix.txt)" = "0 0 0 1" ] || fail "last row not 0 0 0 1"
    "$bin" apply utm.json model.csv "utm.$what.apply.csv" >/dev/null
    # target = M [p; 1], M row-major: an independent computation in awk.
    xyz model.csv | awk 'NR == FNR { for (j = 1; j <= 4; j++) m[FNR, j] = $j; next }
      { for (r = 1; r <= 3; r++) printf "%.17g%s", m[r,1] * $1 + m[r,2] * $2 + m[r,3] * $3 + m[r,4], (r < 3 ? " " : "\n") }' \
      utm.matrix.txt - >utm.awk.txt
    xyz "utm.$what.apply.csv" >"utm.$what.apply.txt"
    check_rel utm.awk.txt "utm.$what.apply.txt" 1e-9 "awk 4x4 vs apply"
    # apply reads the matrix as a transform too (frames local): the same points.
    "$bin" apply utm.matrix.txt model.csv utm.apply_matrix.csv >/dev/null
    xyz utm.apply_matrix.csv >utm.apply_matrix.txt
    check_rel utm.apply_matrix.txt "utm.$what.apply.txt" 1e-12 "apply of the matrix vs apply of the file"
    ;;
  helmert | affine)
    "$bin" transform utm.json --proj-out "utm.$what.proj" --proj-form "$what" >/dev/null
    grep -q "^+proj=$what " "utm.$what.proj" || fail "not a $what string: $(cat "utm.$what.proj")"
    if [ "$what" = helmert ]; then
      grep -q " +convention=position_vector" utm.helmert.proj || fail "no convention"
      grep -q " +exact" utm.helmert.proj || fail "no +exact"
    fi
    "$bin" apply utm.json model.csv "utm.$what.apply.csv" >/dev/null
    # shellcheck disable=SC2046  # the PROJ string is a word list
    xyz model.csv | cct -d 12 $(cat "utm.$what.proj") | awk '{ print $1, $2, $3 }' >"utm.$what.cct.txt"
    xyz "utm.$what.apply.csv" >"utm.$what.apply.txt"
    check_rel "utm.$what.cct.txt" "utm.$what.apply.txt" 1e-9 "cct $what vs apply"
    ;;
  pipeline)
    "$bin" transform crs.json --proj-out crs.proj >crs.transform.txt
    grep -q "^+proj=pipeline " crs.proj || fail "no pipeline: $(cat crs.proj)"
    grep -q "note .*maps into the fit frame" crs.transform.txt || fail "no fit-frame note"
    "$bin" apply crs.json model.csv crs.apply.csv >/dev/null
    # shellcheck disable=SC2046
    xyz model.csv | cct -d 12 $(cat crs.proj) | awk '{ print $1, $2, $3 }' >crs.cct.txt
    xyz crs.apply.csv >crs.apply.txt
    check_rel crs.cct.txt crs.apply.txt 1e-9 "cct pipeline vs apply"
    ;;
  sim3)
    command -v colmap >/dev/null || { echo "colmap not installed: skipped"; exit 77; }
    export QT_QPA_PLATFORM=offscreen
    "$bin" transform local_a.json --sim3-out a.sim3.txt >/dev/null
    rm -rf colmap.c colmap.ct colmap.g && mkdir -p colmap.c colmap.ct
    colmap model_transformer --input_path colmap --output_path colmap.c \
      --transform_path a.sim3.txt >colmap.log 2>&1 || fail "colmap: $(cat colmap.log)"
    colmap model_converter --input_path colmap.c --output_path colmap.ct --output_type TXT \
      >>colmap.log 2>&1 || fail "colmap: $(cat colmap.log)"
    "$bin" apply local_a.json colmap colmap.g/ --output-type colmap-text >/dev/null
    # Points: X Y Z of each id; poses: QW QX QY QZ TX TY TZ (q up to sign).
    pts() { grep -v '^#' "$1/points3D.txt" | sort -n | awk '{ print $1, $2, $3, $4 }'; }
    poses() { grep -v '^#' "$1/images.txt" | awk 'NR % 2 == 1 { s = ($2 < 0 ? -1 : 1);
      print $1, s * $2, s * $3, s * $4, s * $5, $6, $7, $8 }' | sort -n; }
    pts colmap.ct >c.pts; pts colmap.g >g.pts
    poses colmap.ct >c.poses; poses colmap.g >g.poses
    check_rel c.pts g.pts 1e-9 "colmap model_transformer points vs apply"
    check_rel c.poses g.poses 1e-9 "colmap model_transformer poses vs apply"
    ;;
  inverse)
    "$bin" transform utm.json --inverse --transform-out utm.inv.json >/dev/null
    "$bin" transform compose utm.json utm.inv.json --matrix-out utm.id.txt >/dev/null
    printf '1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n' >identity.txt
    # The translation is relative to the transform's own (~5e6 m): scale it before comparing.
    t=$(awk '{ print ($4 < 0 ? -$4 : $4) }' utm.id.txt | sort -g | tail -1)
    awk 'NR < 4 { $4 = $4 / 5e6 } { print }' utm.id.txt >utm.id.scaled.txt
    check_rel utm.id.scaled.txt identity.txt 1e-12 "inverse o forward matrix vs identity"
    "$bin" apply utm.json model.csv fwd.csv >/dev/null
    "$bin" apply utm.inv.json fwd.csv back.csv >/dev/null
    # Through UTM coordinates (~5e6 m) the round trip is exact to their rounding: compare the
    # differences with the magnitude of the coordinates they went through.
    xyz back.csv >back.txt; xyz model.csv >model.txt; xyz fwd.csv >fwd.txt
    d=$(paste -d' ' back.txt model.txt fwd.txt | awk '{ for (i = 1; i <= 3; i++) {
        e = $i - $(i + 3); if (e < 0) e = -e; if (e > m) m = e; v = $(i + 6) < 0 ? -$(i + 6) : $(i + 6); if (v > big) big = v } }
      END { printf "%.3e\n", m / big }')
    awk -v d="$d" 'BEGIN { exit !(d <= 1e-12) }' || fail "inverse(apply(p)) - p: $d of the UTM magnitude"
    echo "inverse(apply(p)) vs p: $d of the coordinates' magnitude (tolerance 1e-12)"
    ;;
  compose)
    "$bin" transform compose local_a.json local_b.json --transform-out ab.json >ab.txt
    grep -q "then .*local_b.json" ab.txt || fail "no 'then' line: $(cat ab.txt)"
    "$bin" apply local_a.json model.csv a.csv >/dev/null
    "$bin" apply local_b.json a.csv ab_seq.csv >/dev/null
    "$bin" apply ab.json model.csv ab_one.csv >/dev/null
    xyz ab_seq.csv >ab_seq.txt; xyz ab_one.csv >ab_one.txt
    check_rel ab_one.txt ab_seq.txt 1e-12 "compose A B vs apply A then B"
    ;;
  icp_init)
    "$bin" icp icp_source.xyz icp_target.xyz --init icp_gcp.json --transform-out icp.json \
      >icp.txt || fail "icp --init: $(cat icp.txt)"
    grep -q "start    --init icp_gcp.json" icp.txt || fail "no start line"
    "$bin" apply icp.json icp_source.xyz icp_applied.xyz >/dev/null
    check_rel icp_applied.xyz icp_target.xyz 1e-9 "icp --init GCP fit vs the true motion"
    # A 4x4 start: the GCP fit's matrix turned 3 degrees more about z through the target's
    # centroid c and shifted 2 cm: A' = Rz A, t' = c + Rz (t - c) + (0.02, 0, 0).
    "$bin" transform icp_gcp.json --matrix-out icp_gcp.txt >/dev/null
    awk 'BEGIN { a = 3 * atan2(0, -1) / 180; c = cos(a); s = sin(a) }
      NR == FNR { cx += $1; cy += $2; n++; next }
      { for (j = 1; j <= 4; j++) m[FNR, j] = $j }
      END { cx /= n; cy /= n; m[1, 4] -= cx; m[2, 4] -= cy
        for (j = 1; j <= 4; j++) { x[j] = c * m[1, j] - s * m[2, j]; y[j] = s * m[1, j] + c * m[2, j] }
        x[4] += cx + 0.02; y[4] += cy
        printf "%.17g %.17g %.17g %.17g\n%.17g %.17g %.17g %.17g\n", x[1], x[2], x[3], x[4], y[1], y[2], y[3], y[4]
        printf "%s %s %s %s\n0 0 0 1\n", m[3, 1], m[3, 2], m[3, 3], m[3, 4] }' icp_target.xyz icp_gcp.txt >icp_start.txt
    "$bin" icp icp_source.xyz icp_target.xyz --init icp_start.txt --transform-out icp_m.json \
      >icp_m.txt || fail "icp --init matrix: $(cat icp_m.txt)"
    "$bin" apply icp_m.json icp_source.xyz icp_applied_m.xyz >/dev/null
    check_rel icp_applied_m.xyz icp_target.xyz 1e-9 "icp --init 4x4 matrix vs the true motion"
    # From the identity the same ICP ends elsewhere (or not at all): --init is what matters.
    "$bin" icp icp_source.xyz icp_target.xyz --transform-out icp_id.json >/dev/null 2>&1 || true
    if [ -f icp_id.json ]; then
      "$bin" apply icp_id.json icp_source.xyz icp_applied_id.xyz >/dev/null
      if d=$(max_rel icp_applied_id.xyz icp_target.xyz) &&
        awk -v d="$d" 'BEGIN { exit !(d <= 1e-6) }'; then
        fail "ICP from the identity also found the motion: the test does not test --init"
      fi
    fi
    ;;
  *) fail "unknown case" ;;
esac
echo "$what: ok"
