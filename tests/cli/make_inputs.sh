#!/usr/bin/env bash
# Generates the corpus inputs that are binary or large, so none is committed:
#   make_inputs.sh OUTDIR
# NUL byte, non-UTF-8 id, a 10 MB single line, a truncated binary PLY, and the 2 M point PLY of
# the interruption test. Deterministic (no random bytes). Run once as the CTest fixture
# cli_inputs.
set -euo pipefail
out=$1
mkdir -p "$out"
cd "$out"

printf 'id,x,y,z\nP1,100,200,300\nP2,120,2\00000,302\nP3,100,220,304\n' >nul_byte.csv
printf 'id,x,y,z\nP1,100,200,300\nP\377\3762,120,200,302\nP3,100,220,304\n' >non_utf8_id.csv
# Latin-1 e-acute (0xE9) alone is not UTF-8 either: a typical legacy-encoded id.
printf 'id,x,y,z\nP1,100,200,300\nPoint\351,120,200,302\nP3,100,220,304\n' >latin1_id.csv
{
  printf 'id,x,y,z\nP1,100,200,'
  head -c 10485760 /dev/zero | tr '\0' '7'
  printf '\nP2,120,200,302\n'
} >line_10mb.csv
# Binary little-endian PLY announcing 100 vertices of 3 doubles (2400 bytes), holding 1000.
{
  printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\n'
  printf 'property double x\nproperty double y\nproperty double z\nend_header\n'
  head -c 1000 /dev/zero
} >truncated_binary.ply

# 2 M point ASCII PLY (~30 MB) for the interruption test: slow enough to stop mid-write.
if [ ! -s big_2m.ply ]; then
  {
    printf 'ply\nformat ascii 1.0\nelement vertex 2000000\n'
    printf 'property float x\nproperty float y\nproperty float z\nend_header\n'
    awk 'BEGIN { for (i = 0; i < 2000000; i++)
                   printf "%d.%03d %d.%03d %d.5\n", i % 1000, i % 997, (i / 1000) % 1000, i % 991, i % 37 }'
  } >big_2m.ply.part
  mv big_2m.ply.part big_2m.ply
fi
