#!/usr/bin/env python3
"""Where the clamp of the stated suite acts: the compliance's sensitivity to the clamp's position
(the FE of the stated deep and slender cantilevers, stated_suite.py, with the body lengthened
into the clamp by one and two voxels, the clamp block moved with it), and, given the suite's
rows (stated_suite.py --json), the clamp's effective offset delta = error / (d ln C / d x) / l0
in spacings, with the slender beam's error predicted from the deep beam's delta. With --layers,
hmps on the deep beam at 5 and 10 across with a clamp block 1, 2 and 4 layers thick (the suite's
is 4), both fits, against the FE at --l0 (1 min more).

Usage: clamp_offset.py [--l0 0.01] [--suite stated_suite.json] [--layers] [--hmps build/app/hmps]
                       [--out DIR]
Prints markdown tables (1 min for the FE at l0 = 0.01); exit 1 if a run fails.
"""
import argparse
import json
import os
import sys
import tempfile

import stated_suite as ss
from case_runs import analyze, fe_compliance, write_case

# the two cantilevers of the stated suite: (name, length, section (y, z), end shear [N])
BEAMS = [("deep_beam", 0.4, (0.1, 0.2), -1000.0), ("slender_beam", 0.8, (0.1, 0.1), -100.0)]


def shifted_doc(name, length, section, force, l0, shift, layers=4, fit="linear"):
    """The stated problem with the body starting at x = -shift and the clamp block (`layers`
    thick) before it."""
    b, h = section
    boxes = [ss.box((-shift, 0, 0), (length, b, h))]
    clamp = ss.box((-shift - layers * l0, 0, 0), (-shift, b, h))
    loads = [ss.face_load((length - l0, 0, 0), (length, b, h), [0, 0, force], "+x")]
    return ss.case_doc(name, l0, lambda _: (boxes, clamp, loads), fit, "block")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--l0", type=float, default=0.01, help="FE voxel size [m]")
    ap.add_argument("--suite", help="rows of stated_suite.py --json")
    ap.add_argument("--layers", action="store_true", help="hmps with clamp blocks 1, 2, 4 thick")
    ap.add_argument("--hmps", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", "build", "app", "hmps"))
    ap.add_argument("--out", default=tempfile.mkdtemp(prefix="hmps-clamp-"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    slope, fe0 = {}, {}
    print("| case | clamp moved out by | FE C [J] | C / C(0) - 1 |")
    print("|---|---|---|---|")
    for name, length, section, force in BEAMS:
        c = []
        for k in range(3):
            doc = shifted_doc(name, length, section, force, a.l0, k * a.l0)
            ck, err = fe_compliance(write_case(doc, a.out, f"{name}_{k}"), "faces")
            if ck is None:
                sys.exit(f"clamp_offset: {name}, shift {k}: FE failed: {err}")
            c.append(ck)
            print(f"| {name} | {k * a.l0:g} m | {ck:.6g} | {100 * (ck / c[0] - 1):+.2f} % |",
                  flush=True)
        slope[name] = (c[1] / c[0] - 1) / a.l0  # d ln C / d x [1/m], one voxel
        fe0[name] = c[0]
        print(f"| {name}: d ln C / d ln L | {slope[name] * length:.2f} | | |")
    if a.layers:
        name, length, section, force = BEAMS[0]
        print()
        print(f"| {name}: across | clamp layers | hmps linear fit / FE - 1 | quadratic fit / FE - 1 |")
        print("|---|---|---|---|")
        for across in (5, 10):
            l0 = section[0] / across
            for layers in (1, 2, 4):
                cells = []
                for fit in ("linear", "quadratic"):
                    stem = f"{name}_{across}_{layers}_{fit}"
                    doc = shifted_doc(name, length, section, force, l0, 0.0, layers, fit)
                    sm, err = analyze(a.hmps, write_case(doc, a.out, stem),
                                      os.path.join(a.out, stem))
                    if sm is None:
                        sys.exit(f"clamp_offset: {stem}: {err}")
                    cells.append(f"{100 * (sm['compliance_J'] / fe0[name] - 1):+.2f} %")
                print(f"| {across} | {layers} | " + " | ".join(cells) + " |", flush=True)
    if not a.suite:
        return
    with open(a.suite) as f:
        rows = [r for r in json.load(f) if "across" in r and r["case"] in slope]
    print()
    print("| case | across | error, quadratic | delta [l0] | error, linear | delta [l0] |")
    print("|---|---|---|---|---|---|")
    deltas = []
    for r in rows:
        if r["case"] != "deep_beam":
            continue
        cells = []
        for fit in ("quadratic", "linear"):
            e = r.get(f"error_{fit}")
            d = e / (slope["deep_beam"] * r["l0"]) if e is not None else None
            if fit == "quadratic" and d is not None:
                deltas.append(d)
            cells += ["" if e is None else f"{100 * e:+.2f} %",
                      "" if d is None else f"{d:.2f}"]
        print(f"| deep_beam | {r['across']} | " + " | ".join(cells) + " |")
    if not deltas:
        return
    delta = sum(deltas) / len(deltas)
    print()
    print(f"| slender_beam | across | error, quadratic | predicted by delta = {delta:.2f} |")
    print("|---|---|---|---|")
    for r in rows:
        if r["case"] == "slender_beam" and r.get("error_quadratic") is not None:
            pred = delta * r["l0"] * slope["slender_beam"]
            print(f"| slender_beam | {r['across']} | {100 * r['error_quadratic']:+.2f} % | "
                  f"{100 * pred:+.2f} % |")


if __name__ == "__main__":
    main()
