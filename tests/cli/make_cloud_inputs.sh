#!/usr/bin/env bash
# Generates the binary point-cloud inputs of apply_formats.cmake (none is committed):
#   make_cloud_inputs.sh OUTDIR
# LAS magic under three names, a NUL byte in a text cloud, a binary PLY whose header under-counts
# its vertices, one with an infinite coordinate, and a binary PCD. Deterministic.
set -euo pipefail
out=$1
mkdir -p "$out"
cd "$out"

# LAS 1.2 public header start: "LASF", then binary fields (never read).
for name in scan.las las_named.xyz las_named.csv; do
  printf 'LASF\000\000\000\000\001\002\000\000' >"$name"
done
printf '1 2 3\n4 5\0006\n' >nul.xyz

ply_header() {  # vertices
  printf 'ply\nformat binary_little_endian 1.0\nelement vertex %s\n' "$1"
  printf 'property float x\nproperty float y\nproperty float z\nend_header\n'
}
one='\000\000\200\077'  # float 1.0, little endian
inf='\000\000\200\177'  # float +inf
# 2 vertices declared (data from byte 115 to 139), 3 written.
{ ply_header 2; for i in 1 2 3; do printf "$one$one$one"; done; } >undercount_binary.ply
{ ply_header 2; printf "$one$one$one"; printf "$one$inf$one"; } >inf_binary.ply

# PCD binary: x y z float, intensity uchar; 2 points (1 2 3 7), (1 1 1 9).
{
  printf '# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n'
  printf 'SIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n'
  printf 'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n'
  printf '\000\000\200\077\000\000\000\100\000\000\100\100\007'
  printf "$one$one$one"'\011'
} >cloud_binary.pcd
