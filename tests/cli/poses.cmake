# Camera models (issue 18): solve with camera centres against camera GNSS, apply to COLMAP,
# Bundler, EO tables; the refusals. Inputs in good/poses/: an 8-image COLMAP text model
# (PINHOLE, 25 points), the same cameras as a Pix4D table, their GNSS in UTM 32N (s = 2, 30
# degrees, one 30 m outlier: DJI_0005.JPG), a two-camera bundle.out.
set(_pg ${_good}/poses)
set(_pw ${_work}/poses)

# Cameras as the model, GNSS as control, matched by image name: RANSAC by default rejects the
# outlier.
cli_case(poses.solve_colmap_gnss SETUP cli_poses_transform
  ARGS --exit 0 --stdout "status +ok" --stdout "RANSAC .*threshold 5 m"
  --stdout "rejected: DJI_0005\\.JPG" --stdout "scale +2\\.00"
  --file-regex ${_pw}.transform.json "\"target_frame\": \"utm:32N"
  -- ${_bin} solve ${_pg}/colmap ${_pg}/gnss_utm32n.csv --control-frame utm:32N
  --transform-out ${_pw}.transform.json)
# An EO table as the model: the same; --no-robust: no RANSAC, the outlier stays in.
cli_case(poses.solve_eo_table ARGS --exit 0 --stdout "rejected: DJI_0005\\.JPG"
  -- ${_bin} solve ${_pg}/eo_pix4d.txt ${_pg}/gnss_utm32n.csv --control-frame utm:32N)
cli_case(poses.solve_no_robust ARGS --exit 0 --stdout "points +8 control, 0 check$"
  -- ${_bin} solve ${_pg}/colmap ${_pg}/gnss_utm32n.csv --control-frame utm:32N --no-robust)
cli_case(poses.solve_robust_and_no_robust ARGS --exit 2 --stderr "alternatives"
  -- ${_bin} solve ${_pg}/colmap ${_pg}/gnss_utm32n.csv --robust 1 --no-robust)

# apply: COLMAP text -> COLMAP text in the UTM grid, binary, a Pix4D table; the header says grid.
cli_case(poses.apply_colmap_text SETUP cli_poses_colmap_out REQUIRES cli_poses_transform
  ARGS --exit 0 --stdout "8 cameras, 25 points -> .*colmap-text.*grid north"
  --file-regex ${_pw}.colmap/images.txt "^# orientations relative to GRID north of utm:32N"
  --file-regex ${_pw}.colmap/images.txt "^1 [-0-9.e]+ .* 1 DJI_0001\\.JPG$"
  --file-regex ${_pw}.colmap/points3D.txt "^1 6[0-9]{5}\\.[0-9]+ 52[0-9]{5}\\.[0-9]+ "
  --no-temp ${_pw}.colmap
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/colmap ${_pw}.colmap/)
cli_case(poses.apply_colmap_bin REQUIRES cli_poses_transform
  ARGS --exit 0 --stdout "colmap-bin" --file-regex ${_pw}.bin/images.bin "DJI_0008"
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/colmap ${_pw}.bin --output-type colmap-bin)
cli_case(poses.apply_colmap_to_pix4d REQUIRES cli_poses_transform
  ARGS --exit 0 --stdout "8 cameras, 25 points .*pix4d"
  --file-regex ${_pw}.cams.txt "^imageName X Y Z Omega Phi Kappa$"
  --file-regex ${_pw}.cams.txt "^DJI_0001\\.JPG 6[0-9]{5}"
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/colmap ${_pw}.cams.txt)
cli_case(poses.apply_pix4d REQUIRES cli_poses_transform
  ARGS --exit 0 --stdout "8 cameras, 0 points .*pix4d"
  --file-regex ${_pw}.eo.txt "^# omega phi kappa in degrees, PATB"
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/eo_pix4d.txt ${_pw}.eo.txt)

# Refusals (exit 2, nothing written): affine, an EO table as COLMAP, a geodetic output frame,
# an unknown output type; a bundle.out has no names for solve.
cli_case(poses.apply_affine_refused ARGS --exit 2
  --stderr "an affine transform cannot be applied to a camera model"
  --no-file ${_pw}.affine.txt
  -- ${_bin} apply ${_pg}/transform_affine.json ${_pg}/eo_pix4d.txt ${_pw}.affine.txt)
cli_case(poses.apply_eo_to_colmap_refused ARGS --exit 2 --stderr "no COLMAP intrinsics"
  --no-file ${_pw}.eo_colmap
  -- ${_bin} apply ${_good}/transform_local.json ${_pg}/eo_pix4d.txt ${_pw}.eo_colmap/)
cli_case(poses.apply_geodetic_refused REQUIRES cli_poses_transform ARGS --exit 2
  --stderr "geodetic output frame" --no-file ${_pw}.geo.txt
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/eo_pix4d.txt ${_pw}.geo.txt --to geodetic)
# A CRS frame would need a PROJ datum transformation for the centres and the frame rotations,
# which camera models do not take yet: refused, nothing written (issue 16 x issue 18).
cli_case(poses.apply_crs_refused REQUIRES cli_poses_transform ARGS --exit 2
  --stderr "is not supported yet" --no-file ${_pw}.crs
  -- ${_bin} apply ${_pw}.transform.json ${_pg}/colmap ${_pw}.crs/ --to EPSG:32632)
cli_case(poses.apply_bad_output_type ARGS --exit 2 --stderr "not a camera-model format"
  -- ${_bin} apply ${_good}/transform_local.json ${_pg}/colmap ${_pw}.x --output-type ply_ascii)
# Bad input (exit 1) names file, line and cause.
cli_case(poses.bad_quaternion ARGS --exit 1
  --stderr "bad_quaternion/images\\.txt:4: the quaternion \\(QW, QX, QY, QZ\\) has length"
  --no-file ${_pw}.badq.txt
  -- ${_bin} apply ${_good}/transform_local.json ${_pg}/bad_quaternion ${_pw}.badq.txt)

# Interop: COLMAP 3.8 reads the written model (skipped when colmap is not installed).
add_test(NAME cli.poses.colmap_reads_output COMMAND ${GEORIENT_BASH} -c
  "command -v colmap >/dev/null || { echo 'colmap not installed: skipped'; exit 77; }; export QT_QPA_PLATFORM=offscreen; rm -rf '${_pw}.cbin' '${_pw}.ctxt' && mkdir -p '${_pw}.cbin' '${_pw}.ctxt' && colmap model_converter --input_path '${_pw}.colmap' --output_path '${_pw}.cbin' --output_type BIN && colmap model_converter --input_path '${_pw}.cbin' --output_path '${_pw}.ctxt' --output_type TXT && colmap model_analyzer --path '${_pw}.cbin' 2>&1 | grep -E 'Registered images: 8' && grep -q DJI_0008 '${_pw}.ctxt/images.txt'")
set_tests_properties(cli.poses.colmap_reads_output PROPERTIES LABELS cli SKIP_RETURN_CODE 77
  TIMEOUT 60 FIXTURES_REQUIRED "cli_inputs;cli_poses_colmap_out")

# Bundler: a nadir camera (R = I: looks down -z) at (0, 0, 10) and an unreconstructed one (all
# zeros, copied); transform_local.json is s = 2, t = (100, 200, 300): C' = (100, 200, 320), so
# t' = -R C' = (-100, -200, -320); the point (1, 2, 0) becomes (102, 204, 300); the view list
# is kept.
cli_case(poses.apply_bundler ARGS --exit 0 --stdout "1 cameras, 1 points .*bundler.*1 unposed"
  --file-regex ${_pw}.bundle.out "^-100 -200 -320$" --file-regex ${_pw}.bundle.out "^102 204 300$"
  --file-regex ${_pw}.bundle.out "^1 0 5 100 -200$"
  -- ${_bin} apply ${_good}/transform_local.json ${_pg}/bundle.out ${_pw}.bundle.out)
cli_case(poses.solve_bundler_refused ARGS --exit 2 --stderr "bundle.out has no image names"
  -- ${_bin} solve ${_pg}/bundle.out ${_pg}/gnss_utm32n.csv --control-frame utm:32N)
