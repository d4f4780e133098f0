#!/usr/bin/env python3
"""The surface settings table of docs/surfaces.md: `hmps mesh` of form-finding results with each
setting, its checks, volume change, largest offset from the particles' cubes, particle centres
left outside, triangles and time.

Usage: surface_table.py HMPS RESULT_DIR [RESULT_DIR ...]  (Markdown on stdout)
"""
import json
import os
import subprocess
import sys
import tempfile
import time

HMPS = sys.argv[1]
RESULTS = sys.argv[2:]

# (label, extra arguments of hmps mesh); remeshing edges in units of l0 (filled in per result)
SETTINGS = [
    ("staircase, refinement 2", ["--staircase", "--refinement", "2"]),
    ("staircase, refinement 3", ["--staircase"]),
    ("smooth 0 steps (topology level set only)", ["--smooth", "0"]),
    ("smooth 4 steps", ["--smooth", "4"]),
    ("smooth 16 steps (default)", []),
    ("smooth 64 steps", ["--smooth", "64"]),
    ("smooth 16, max offset 0.25 l0", ["--max-offset", "0.25"]),
    ("smooth 16, refinement 2", ["--refinement", "2"]),
    ("smooth 16, refinement 5", ["--refinement", "5"]),
    ("smooth 16, adaptivity 0.2", ["--adaptivity", "0.2"]),
    ("smooth 16, remeshed to 0.5 l0 edges", ["REMESH", 0.5]),
    ("smooth 16, remeshed to 1 l0 edges", ["REMESH", 1.0]),
]


def summary_l0(result):
    with open(os.path.join(result, "summary.json")) as f:
        s = json.load(f)
    return s["l0"], s.get("particles", 0)


def row(result, label, args, l0, tmp):
    if args and args[0] == "REMESH":
        args = ["--remesh", repr(args[1] * l0)]
    out = os.path.join(tmp, "s.stl")
    t0 = time.time()
    p = subprocess.run([HMPS, "mesh", result, "--out", out] + args, capture_output=True,
                       text=True)
    wall = time.time() - t0
    try:
        r = json.loads(p.stdout)
    except json.JSONDecodeError:
        return "| %s | failed: %s |" % (label, p.stderr.strip().splitlines()[-1:])
    checks = "yes" if r["closed"] and r["manifold"] and r["outward"] and \
        not r["self_intersecting"] else "**no**"
    return "| %s | %s | %+.2f %% | %.3f | %s | %s | %d | %.1f |" % (
        label, checks, 100 * r["volume_error"], r["mean_offset_l0"],
        "%.2f" % r["max_offset_l0"] if "max_offset_l0" in r else "0 (is the cube union)",
        r.get("particles_outside", 0), r["triangles"], wall)


def main():
    tmp = tempfile.mkdtemp(prefix="hmps-surface-")
    for result in RESULTS:
        l0, n = summary_l0(result)
        print("\n**%s** (%d particles, l0 = %g m)\n" % (result, n, l0))
        print("| setting | closed, manifold, outward, no self-intersection | volume change "
              "| mean offset [l0] | largest offset [l0] | centres outside | triangles | s |")
        print("|---|---|---|---|---|---|---|---|")
        for label, args in SETTINGS:
            print(row(result, label, args, l0, tmp))
            sys.stdout.flush()


main()
