#!/usr/bin/env bash
# The main job on sample_data/: georeference the UAV block on its WGS84 control (three check
# points, one planted blunder), then bring the model's point cloud into UTM 32N.
#   scripts/run-sample.sh [PATH_TO_GEORIENT]     outputs go to build/sample/ (GEORIENT_SAMPLE_OUT)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
georient=${1:-$root/build/apps/georient}
out=${GEORIENT_SAMPLE_OUT:-$root/build/sample}
mkdir -p "$out"
cd "$root"
set -x
"$georient" solve sample_data/model.csv sample_data/control_geodetic.csv \
  --control-frame geodetic --check CP1,CP2,CP3 --snoop \
  --json "$out/report.json" --transform-out "$out/transform.json" \
  --report "$out/report.html" --geojson "$out/points.geojson"
"$georient" apply "$out/transform.json" sample_data/model_cloud.ply "$out/model_cloud_utm32n.ply" \
  --to utm:32N
