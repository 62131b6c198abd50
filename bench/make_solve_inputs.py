#!/usr/bin/env python3
"""Writes a model and a control coordinate file for measuring `georient solve` (memory, time).

    make_solve_inputs.py MODEL.csv CONTROL.csv N [--utm] [--sigmas]

Model: `id,x,y,z`, a 1000 m x 1000 m terrain-like sheet in a local frame, ids P0..P{N-1}.
Control: the same points under a similarity (s = 1.0002, a rotation about z of 0.3 rad), plus a
deterministic millimetre-level perturbation; in a local frame (`id,x,y,z`) or, with --utm, as
UTM zone 32N grid coordinates (`id,e,n,h`, read with --control-frame utm:32N). --sigmas adds
per-axis standard deviations (sx,sy,sz or se,sn,su, metres). Deterministic (no random numbers).
"""
import math
import sys


def main():
    model_path, control_path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    utm = "--utm" in sys.argv[4:]
    sigmas = "--sigmas" in sys.argv[4:]
    s, a = 1.0002, 0.3
    c, si = math.cos(a), math.sin(a)
    t = (500000.0, 5200000.0, 400.0) if utm else (1000.0, 2000.0, 30.0)
    axes = ("e", "n", "h") if utm else ("x", "y", "z")
    head = "id," + ",".join(axes)
    if sigmas:
        head += ",s" + axes[0] + ",s" + axes[1] + ",s" + ("u" if utm else "z")
    side = max(1, int(math.sqrt(n)))
    with open(model_path, "w") as fm, open(control_path, "w") as fc:
        fm.write("id,x,y,z\n")
        fc.write(head + "\n")
        for i in range(n):
            x = 1000.0 * (i % side) / side
            y = 1000.0 * (i // side) / side
            z = 20.0 * math.sin(x / 90.0) * math.cos(y / 70.0)
            fm.write("P%d,%.4f,%.4f,%.4f\n" % (i, x, y, z))
            d = 0.003 * math.sin(i * 0.7), 0.003 * math.cos(i * 1.3), 0.004 * math.sin(i * 2.1)
            e = s * (c * x - si * y) + t[0] + d[0]
            nn = s * (si * x + c * y) + t[1] + d[1]
            h = s * z + t[2] + d[2]
            line = "P%d,%.4f,%.4f,%.4f" % (i, e, nn, h)
            if sigmas:
                line += ",0.005,0.005,0.008"
            fc.write(line + "\n")


if __name__ == "__main__":
    main()
