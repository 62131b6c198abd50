#!/usr/bin/env python3
"""Markdown tables for docs/PERFORMANCE.md from a closed_form_bench JSON file.

    build/bench/closed_form_bench --benchmark_repetitions=3 --benchmark_min_time=0.2 \\
        --benchmark_enable_random_interleaving=true \\
        --benchmark_out=bench.json --benchmark_out_format=json
    bench/perf_tables.py bench.json

Prints three tables: the CPU time per call (median of the repetitions) of every benchmark and N,
the ratios the issue's targets are stated in (time / stream, umeyama / time) and the solves per
second at N = 4. Only the Python standard library is used.
"""
import json
import sys

SIZES = [4, 10, 100, 1000, 10000, 1000000]


def fmt_time(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.2f} µs"
    return f"{ns:.0f} ns" if ns >= 100 else f"{ns:.1f} ns"


def main(path):
    with open(path) as f:
        data = json.load(f)
    times = {}  # name -> N -> CPU ns (median)
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median" or b.get("error_occurred"):
            continue
        name, n = b["run_name"].rsplit("/", 1)
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b["time_unit"]]
        times.setdefault(name, {})[int(n)] = b["cpu_time"] * scale
    ctx = data["context"]
    print(f"Run: {ctx['date']}, {ctx['num_cpus']} CPUs at {ctx['mhz_per_cpu']} MHz, "
          f"load average {ctx.get('load_avg', '?')}.\n")

    order = ["stream", "moments", "umeyama"]
    order += sorted(n for n in times if n.startswith("moments_kernel/"))
    order += sorted(n for n in times if n.startswith("solve/"))
    order += sorted(n for n in times if n.startswith("status_only/"))
    print("| benchmark | " + " | ".join(f"N = {n:g}" for n in SIZES) + " |")
    print("| --- " * (len(SIZES) + 1) + "|")
    for name in order:
        row = [fmt_time(times[name][n]) if n in times[name] else "–" for n in SIZES]
        print(f"| `{name}` | " + " | ".join(row) + " |")

    def ratio_row(label, f):
        cells = []
        for n in SIZES:
            try:
                cells.append(f"{f(n):.2f}")
            except (KeyError, ZeroDivisionError):
                cells.append("–")
        print(f"| {label} | " + " | ".join(cells) + " |")

    print("\n| ratio | " + " | ".join(f"N = {n:g}" for n in SIZES) + " |")
    print("| --- " * (len(SIZES) + 1) + "|")
    solvers = [n for n in order if n.startswith(("solve/", "status_only/"))]
    ratio_row("`moments` / stream", lambda n: times["moments"][n] / times["stream"][n])
    for kind in ("solve/", "status_only/"):
        group = [s for s in solvers if s.startswith(kind)]
        ratio_row(f"`{kind}*` / stream, min",
                  lambda n, g=group: min(times[s][n] for s in g) / times["stream"][n])
        ratio_row(f"`{kind}*` / stream, max",
                  lambda n, g=group: max(times[s][n] for s in g) / times["stream"][n])
    for s in ("solve/arun_svd", "solve/horn_quaternion", "status_only/arun_svd",
              "status_only/horn_quaternion", "status_only/affine", "status_only/exact_so3"):
        ratio_row(f"umeyama / `{s}`", lambda n, s=s: times["umeyama"][n] / times[s][n])
    for kind in ("solve/", "status_only/"):
        group = [s for s in solvers if s.startswith(kind)]
        ratio_row(f"umeyama / `{kind}*`, min",
                  lambda n, g=group: min(times["umeyama"][n] / times[s][n] for s in g))

    print("\nSolves per second at N = 4 (CPU): " + ", ".join(
        f"`{s}` {1e9 / times[s][4]:.2g}" for s in ["umeyama"] + solvers if 4 in times[s]))


if __name__ == "__main__":
    main(sys.argv[1])
