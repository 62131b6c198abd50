#!/usr/bin/env python3
"""Writes a synthetic binary little-endian PLY cloud for timing `georient apply`.

    make_cloud_ply.py OUT.ply N [--normals]

Vertices: float x y z (a 1000 m x 1000 m terrain-like sheet), optionally float nx ny nz (unit
normals), then uchar red green blue. Deterministic (no random numbers).
"""
import math
import struct
import sys


def main():
    out, n = sys.argv[1], int(sys.argv[2])
    normals = "--normals" in sys.argv[3:]
    props = ["float x", "float y", "float z"]
    if normals:
        props += ["float nx", "float ny", "float nz"]
    props += ["uchar red", "uchar green", "uchar blue"]
    header = "ply\nformat binary_little_endian 1.0\ncomment make_cloud_ply.py\n"
    header += "element vertex %d\n" % n
    header += "".join("property %s\n" % p for p in props) + "end_header\n"
    rec = struct.Struct("<ffffffBBB" if normals else "<fffBBB")
    block = 1 << 16
    with open(out, "wb") as f:
        f.write(header.encode("ascii"))
        for start in range(0, n, block):
            buf = bytearray(rec.size * min(block, n - start))
            for j, i in enumerate(range(start, min(start + block, n))):
                x = (i % 10000) * 0.1
                y = (i // 10000) * 0.1 % 1000.0
                z = 400.0 + 3.0 * math.sin(x * 0.01) + 2.0 * math.cos(y * 0.013)
                c = (i % 251, i % 241, i % 239)
                if normals:
                    gx, gy = -0.03 * math.cos(x * 0.01), 0.026 * math.sin(y * 0.013)
                    s = 1.0 / math.sqrt(gx * gx + gy * gy + 1.0)
                    rec.pack_into(buf, j * rec.size, x, y, z, gx * s, gy * s, s, *c)
                else:
                    rec.pack_into(buf, j * rec.size, x, y, z, *c)
            f.write(buf)


if __name__ == "__main__":
    main()
