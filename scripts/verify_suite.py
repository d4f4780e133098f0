#!/usr/bin/env python3
"""The inner model against continuum FE of the same problem, beyond the cantilever family it was
tuned on: an L-bracket (re-entrant corner), a plate with a hole in tension, a torsion bar, a
deep beam (L/h = 2), and strips one to four particles thick in bending and in tension.

Each case is an analysis JSON (written to --out); `hmps analyze` solves it (Newton, small
load) with the default model and with the quadratic fit, and scripts/fe_judge.py solves the same voxels with CalculiX (one C3D8I hexahedron per
particle, and C3D20R as a check of the FE side) with hmps's own placement: the supported
particles' voxel nodes fixed, each loaded particle's force spread over its voxel's nodes. The
compliance f . u of both is compared: hmps C / FE C - 1 is the model error for the same
problem (the placement error against loads on faces is a separate question).

Usage: verify_suite.py [--hmps build/app/hmps] [--out results/verify_suite] [--only A,B]
                       [--json FILE] [--check]
Prints a markdown table; exit 1 if a case fails to run, or with --check if a model error leaves
the bounds measured on 2026-12-16 (CHECKS below; the regression test of the suite).
"""
import argparse
import json
import os
import sys

from case_runs import analyze, fe_compliance, write_case

HERE = os.path.dirname(os.path.abspath(__file__))
STEEL = {"E": 210e9, "poisson": 0.3, "density": 7850}


# --check: the largest |hmps C / FE C - 1| allowed per model and case group, a little above what
# was measured (docs/results.md "Reference suite"): tension and the solid shapes are the default
# model's claims, and the quadratic fit's on every member three or more particles thick
CHECKS = {
    "linear": [("tension", 0.01), ("plate_hole", 0.01), ("deep_beam", 0.01), ("l_bracket", 0.04)],
    "quadratic": [("l_bracket", 0.01), ("plate_hole", 0.01), ("torsion_bar", 0.02),
                  ("deep_beam", 0.03), ("t3_", 0.03), ("t4_", 0.03)],
}


def check(row):
    """The bounds a case's row breaks, as messages."""
    bad = []
    for model, key in (("linear", "model_error"), ("quadratic", "model_error_quadratic")):
        for group, bound in CHECKS[model]:
            if group in row["case"]:
                e = row.get(key)
                if e is None or abs(e) > bound:
                    bad.append(f"{row['case']}: {model} model error {e} beyond {bound}")
    return bad


def box(lo, hi):
    return {"min": list(lo), "max": list(hi)}


def region(lo, hi):
    return {"box": box(lo, hi)}


def case(name, l0, boxes, constraints, loads, description):
    return {"name": name, "description": description, "material": STEEL,
            "lattice": {"l0": l0, "boxes": boxes},
            "constraints": constraints, "loads": loads,
            "solver": {"strategy": "newton", "tolerance": 1e-9}}


def cases():
    """The suite: (name, case JSON). Lengths in m, forces in N (small: a linear response)."""
    l0 = 0.01
    out = []
    # L-bracket: a horizontal arm 0.4 long and a vertical arm 0.4 high, 0.1 x 0.1 sections,
    # clamped at the top of the vertical arm, loaded downward at the end of the horizontal one;
    # the re-entrant corner at (0.1, 0.1) concentrates the stress
    out.append(case(
        "l_bracket", l0,
        [box((0, 0, 0), (0.4, 0.1, 0.1)), box((0, 0, 0.1), (0.1, 0.1, 0.4))],
        [{"region": region((0, 0, 0.39), (0.1, 0.1, 0.4)), "fix": ["x", "y", "z"]}],
        [{"region": region((0.39, 0, 0), (0.4, 0.1, 0.1)), "force": [0, 0, -1000.0]}],
        "L-bracket, arms 0.4 m, sections 0.1 x 0.1 m, l0 = 0.01 m"))
    # plate with a square hole in tension: 0.6 x 0.3 x 0.04, hole 0.1 x 0.1 at the centre
    t = 0.04
    out.append(case(
        "plate_hole", l0,
        [box((0, 0, 0), (0.25, 0.3, t)), box((0.35, 0, 0), (0.6, 0.3, t)),
         box((0.25, 0, 0), (0.35, 0.1, t)), box((0.25, 0.2, 0), (0.35, 0.3, t))],
        [{"region": region((0, 0, 0), (0.01, 0.3, t)), "fix": ["x", "y", "z"]}],
        [{"region": region((0.59, 0, 0), (0.6, 0.3, t)), "force": [10000.0, 0, 0]}],
        "plate 0.6 x 0.3 x 0.04 m with a 0.1 m square hole, clamped end, tension"))
    # torsion bar: 0.5 long, 0.1 x 0.1 section, a couple of two opposite edge loads at the end
    out.append(case(
        "torsion_bar", l0,
        [box((0, 0, 0), (0.5, 0.1, 0.1))],
        [{"region": region((0, 0, 0), (0.01, 0.1, 0.1)), "fix": ["x", "y", "z"]}],
        [{"region": region((0.49, 0, 0), (0.5, 0.01, 0.1)), "force": [0, 0, -1000.0]},
         {"region": region((0.49, 0.09, 0), (0.5, 0.1, 0.1)), "force": [0, 0, 1000.0]}],
        "torsion bar 0.5 m, 0.1 x 0.1 m section, end couple of edge loads"))
    # deep beam: L/h = 2 (0.4 x 0.1 x 0.2), clamped end, end load
    out.append(case(
        "deep_beam", l0,
        [box((0, 0, 0), (0.4, 0.1, 0.2))],
        [{"region": region((0, 0, 0), (0.01, 0.1, 0.2)), "fix": ["x", "y", "z"]}],
        [{"region": region((0.39, 0, 0), (0.4, 0.1, 0.2)), "force": [0, 0, -1000.0]}],
        "deep cantilever L/h = 2, 0.4 x 0.1 x 0.2 m"))
    # thin strips: 0.3 long, 0.1 wide, k particles thick (z), clamped at x = 0, bent by an end
    # load across their thickness, or pulled along x
    for k in (1, 2, 3, 4):
        h = k * l0
        for mode, force in (("bending", [0, 0, -100.0 * k ** 3]), ("tension", [1e5 * k, 0, 0])):
            out.append(case(
                f"strip_t{k}_{mode}", l0,
                [box((0, 0, 0), (0.3, 0.1, h))],
                [{"region": region((0, 0, 0), (0.01, 0.1, h)), "fix": ["x", "y", "z"]}],
                [{"region": region((0.29, 0, 0), (0.3, 0.1, h)), "force": force}],
                f"strip 0.3 x 0.1 m, {k} particle(s) thick, {mode}"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hmps", default=os.path.join(HERE, "..", "build", "app", "hmps"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "results", "verify_suite"))
    ap.add_argument("--only", default="", help="comma-separated parts of case names")
    ap.add_argument("--json")
    ap.add_argument("--check", action="store_true", help="fail beyond the measured bounds")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows, failed = [], False
    print("| case | particles | FE C3D8I [J] | C3D20R / C3D8I - 1 | hmps (linear fit, c = 3.5, the "
          "default) / FE - 1 | hmps (quadratic fit, c = 20) / FE - 1 |")
    print("|---|---|---|---|---|---|")
    for doc in cases():
        name = doc["name"]
        if a.only and not any(part in name for part in a.only.split(",")):
            continue
        file = write_case(doc, a.out, name)
        quad = json.loads(json.dumps(doc))
        quad["lattice"]["fit"] = "quadratic"
        qfile = write_case(quad, a.out, name + "_quadratic")
        s, err = analyze(a.hmps, file, os.path.join(a.out, name))
        if s is None:
            # a problem the program refuses (it says why) is reported, not a failure
            print(f"| {name} | | | | refused: {err} | |")
            rows.append({"case": name, "refused": err})
            continue
        sq, errq = analyze(a.hmps, qfile, os.path.join(a.out, name + "_quadratic"))
        fe8, _ = fe_compliance(file, "particles")
        fe20, _ = fe_compliance(file, "particles", c3d20r=True)
        if fe8 is None or fe20 is None:
            failed = True
            print(f"| {name} | {s['particles']} | FE failed | | | |")
            continue
        c = s["compliance_J"]
        cq = sq["compliance_J"] if sq else None
        row = {"case": name, "particles": s["particles"], "fe_C3D8I": fe8, "fe_C3D20R": fe20,
               "hmps_C": c, "hmps_C_quadratic": cq, "model_error": c / fe8 - 1,
               "model_error_quadratic": cq / fe8 - 1 if cq else None,
               "fe_element_difference": fe20 / fe8 - 1}
        rows.append(row)
        broken = check(row) if a.check else []
        failed = failed or bool(broken)
        for b in broken:
            print("check failed: " + b, file=sys.stderr)
        qtext = f"{100 * (cq / fe8 - 1):+.1f} %" if cq else f"failed: {errq}"
        print(f"| {name} | {s['particles']} | {fe8:.6g} | {100 * (fe20 / fe8 - 1):+.1f} % | "
              f"{100 * (c / fe8 - 1):+.1f} % | {qtext} |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
