#!/usr/bin/env python3
"""Where the load acts: an end load on the particle centres (the default) against the same load
on the loaded face ("face": "+x"), for a clamped square bar 0.04 x 0.012 x 0.012 m in bending and
tension at l0 = 0.004 / 0.002 / 0.001 (3 / 6 / 12 particles across), each against the continuum
FE of the stated problem: the bar clamped on its x = 0 face, the force shared by the nodes of its
x = L face (fe_judge.py --placement faces, C3D8I on a 0.001 and a 0.0005 m grid), and against
beam theory (Timoshenko with kappa = 5/6; F L / (E A)). The total error a designer gets is the
hmps / FE - 1 columns. Usage: placement_study.py [--hmps PATH] [--out DIR] [--json FILE]
"""
import argparse
import json
import os
import sys

from case_runs import analyze, fe_compliance, write_case as write

HERE = os.path.dirname(os.path.abspath(__file__))
L, B, E, NU = 0.04, 0.012, 210e9, 0.3


def case(l0, force, face):
    doc = {"name": "placement", "material": {"E": E, "poisson": NU, "density": 7850},
           "lattice": {"l0": l0, "boxes": [{"min": [-4 * l0, 0, 0], "max": [L, B, B]}]},
           "constraints": [{"region": {"box": {"min": [-4 * l0, 0, 0], "max": [0, B, B]}},
                            "fix": ["x", "y", "z"]}],
           "loads": [{"region": {"box": {"min": [L - l0, 0, 0], "max": [L, B, B]}},
                      "force": force}]}
    if face:
        doc["loads"][0]["face"] = "+x"
    return doc


def hmps_c(hmps, file, out):
    s, err = analyze(hmps, file, out)
    if s is None:
        sys.exit("placement_study: hmps failed on %s: %s" % (file, err))
    return s["compliance_J"]


def fe_c(file):
    c, err = fe_compliance(file, "faces")
    if c is None:
        sys.exit("placement_study: fe_judge failed on %s: %s" % (file, err))
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hmps", default=os.path.join(HERE, "..", "build", "app", "hmps"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "results", "placement_study"))
    ap.add_argument("--json")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    A, I, G = B * B, B ** 4 / 12, E / (2 * (1 + NU))
    modes = {"bending": ([0, 0, -1.0], L ** 3 / (3 * E * I) + L / (5 / 6 * G * A)),
             "tension": ([1.0, 0, 0], L / (E * A))}
    rows = []
    print("| load | l0 [m] | particles across | hmps centres / FE - 1 | hmps face / FE - 1 | "
          "hmps centres / theory - 1 | hmps face / theory - 1 |")
    print("|---|---|---|---|---|---|---|")
    for mode, (force, theory) in modes.items():
        # the stated problem: a thin load region on the finest grids, which fe_judge places on
        # the x = L face; the clamp block's nodes are all fixed, so the bar is clamped at x = 0
        fe = {}
        for lf in (0.001, 0.0005):
            fe[lf] = fe_c(write(case(lf, force, False), a.out, "fe_%s_%g" % (mode, lf)))
        ref = fe[0.0005]
        for l0 in (0.004, 0.002, 0.001):
            c = {}
            for face in (False, True):
                name = "%s_%g_%s" % (mode, l0, "face" if face else "centres")
                c[face] = hmps_c(a.hmps, write(case(l0, force, face), a.out, name),
                                 os.path.join(a.out, name))
            row = {"load": mode, "l0": l0, "across": round(B / l0), "fe_C": ref,
                   "fe_C_0.001": fe[0.001], "theory_C": theory, "hmps_C_centres": c[False],
                   "hmps_C_face": c[True]}
            rows.append(row)
            print("| %s | %g | %d | %+.1f %% | %+.1f %% | %+.1f %% | %+.1f %% |" % (
                mode, l0, row["across"], 100 * (c[False] / ref - 1), 100 * (c[True] / ref - 1),
                100 * (c[False] / theory - 1), 100 * (c[True] / theory - 1)), flush=True)
        print("| %s: FE C3D8I 0.001 / 0.0005 grid - 1 | %+.2f %%; FE / theory - 1: %+.1f %% |"
              % (mode, 100 * (fe[0.001] / ref - 1), 100 * (ref / theory - 1)))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
