#!/usr/bin/env python3
"""The reference suite as the problems are stated: each shape clamped on a face and loaded on a
face, solved by hmps at three spacings (5, 10 and 20 particles across its thinnest dimension,
where the FE of the finest spacing stays affordable) and compared with the continuum FE of the
stated problem on the finest grid, with the observed convergence order of the error.

The total error a designer gets: model error and placement error together. In hmps the clamp
holds the clamped face (a face constraint, "face": "-x": fixed points without energy at the
face centres of the body's layer there; --clamp block: a block of fixed particles four layers
thick outside the body instead, which acts about 0.23 l0 beyond the face, see clamp_offset.py)
and each load acts on its face ("face": "+x"); in the FE (scripts/fe_judge.py --placement
faces, CalculiX C3D8I, one hexahedron per voxel) the nodes of the clamped face are fixed and
each load is a uniform traction on its face. The FE of the finest spacing is the
reference; the FE of the middle spacing shows how far that is from converged.

Usage: stated_suite.py [--hmps build/app/hmps] [--out results/stated_suite] [--only A,B]
                       [--json FILE] [--fits linear,quadratic] [--clamp face|block] [--coarse]
                       [--check]
--coarse: only the two coarser spacings, the reference FE on the middle one (a quick look).
--check (with --coarse): fail where an error leaves the bounds measured on 2026-12-16 (COARSE_CHECKS;
the ctest entry stated_suite_quick).
Prints markdown tables; exit 1 if a run fails or a check does.
"""
import argparse
import json
import math
import os
import sys

from case_runs import analyze, fe_compliance, write_case

HERE = os.path.dirname(os.path.abspath(__file__))
STEEL = {"E": 210e9, "poisson": 0.3, "density": 7850}


# --check with --coarse: the largest |hmps C / FE C - 1| per (case, particles across, fit), a
# little above what was measured (docs/results.md "The suite as stated"; the coarse mode's
# reference is the 10-across FE)
COARSE_CHECKS = {
    ("l_bracket", 5, "linear", "block"): 0.09, ("l_bracket", 10, "linear", "block"): 0.03,
    ("l_bracket", 5, "quadratic", "block"): 0.025, ("l_bracket", 10, "quadratic", "block"): 0.005,
    ("torsion_bar", 5, "linear", "block"): 0.23, ("torsion_bar", 10, "linear", "block"): 0.075,
    ("torsion_bar", 5, "quadratic", "block"): 0.06, ("torsion_bar", 10, "quadratic", "block"): 0.015,
    ("plate_hole", 10, "quadratic", "block"): 0.005, ("deep_beam", 10, "quadratic", "block"): 0.02,
    ("slender_beam", 10, "quadratic", "block"): 0.01,
    # the face clamp (measured 2026-12-16 at 5 / 10 across: L-bracket -9.67 / -3.10 % linear,
    # -2.18 / -0.50 % quadratic; torsion -22.73 / -7.26 %, -4.50 / +1.24 %; plate -0.12 % and deep
    # beam +0.30 % quadratic at 10; deep beam linear -0.66 / +0.01 %; slender +0.11 % at 10)
    ("l_bracket", 5, "linear", "face"): 0.10, ("l_bracket", 10, "linear", "face"): 0.035,
    ("l_bracket", 5, "quadratic", "face"): 0.025, ("l_bracket", 10, "quadratic", "face"): 0.007,
    ("torsion_bar", 5, "linear", "face"): 0.24, ("torsion_bar", 10, "linear", "face"): 0.08,
    ("torsion_bar", 5, "quadratic", "face"): 0.05, ("torsion_bar", 10, "quadratic", "face"): 0.015,
    ("plate_hole", 10, "quadratic", "face"): 0.004, ("deep_beam", 5, "linear", "face"): 0.01,
    # the plate at 5 across with the volume weights at the hole's edges (-1.42 / -1.34 %)
    ("plate_hole", 5, "linear", "face"): 0.02, ("plate_hole", 5, "quadratic", "face"): 0.02,
    ("deep_beam", 10, "linear", "face"): 0.004, ("deep_beam", 5, "quadratic", "face"): 0.005,
    ("deep_beam", 10, "quadratic", "face"): 0.005, ("slender_beam", 10, "quadratic", "face"): 0.004,
}


def box(lo, hi):
    return {"min": list(lo), "max": list(hi)}


def region(lo, hi):
    return {"box": box(lo, hi)}


def face_load(lo, hi, force, face):
    return {"region": region(lo, hi), "force": force, "face": face}


def shapes():
    """(name, thinnest dimension [m], builder(l0) -> (boxes, clamp box, loads)). Lengths in m,
    forces in N (small: a linear response)."""
    out = []

    # L-bracket: horizontal arm 0.4 along x, vertical arm 0.4 high, sections 0.1 x 0.1; clamped
    # on the top face of the vertical arm (z = 0.4), loaded downward on the end face x = 0.4
    def l_bracket(l0):
        return ([box((0, 0, 0), (0.4, 0.1, 0.1)), box((0, 0, 0.1), (0.1, 0.1, 0.4))],
                box((0, 0, 0.4), (0.1, 0.1, 0.4 + 4 * l0)),
                [face_load((0.4 - l0, 0, 0), (0.4, 0.1, 0.1), [0, 0, -1000.0], "+x")])
    out.append(("l_bracket", 0.1, l_bracket))

    # plate 0.4 x 0.2 x 0.04 with a 0.08 square hole at its centre, clamped on x = 0, pulled on
    # x = 0.4
    def plate_hole(l0):
        t = 0.04
        return ([box((0, 0, 0), (0.16, 0.2, t)), box((0.24, 0, 0), (0.4, 0.2, t)),
                 box((0.16, 0, 0), (0.24, 0.06, t)), box((0.16, 0.14, 0), (0.24, 0.2, t))],
                box((-4 * l0, 0, 0), (0, 0.2, t)),
                [face_load((0.4 - l0, 0, 0), (0.4, 0.2, t), [10000.0, 0, 0], "+x")])
    out.append(("plate_hole", 0.04, plate_hole))

    # torsion bar 0.5 x 0.1 x 0.1, clamped on x = 0; on the end face the outer fifths of the
    # width carry opposite vertical forces (a couple of 0.08 m lever arm)
    def torsion_bar(l0):
        return ([box((0, 0, 0), (0.5, 0.1, 0.1))],
                box((-4 * l0, 0, 0), (0, 0.1, 0.1)),
                [face_load((0.5 - l0, 0, 0), (0.5, 0.02, 0.1), [0, 0, -1000.0], "+x"),
                 face_load((0.5 - l0, 0.08, 0), (0.5, 0.1, 0.1), [0, 0, 1000.0], "+x")])
    out.append(("torsion_bar", 0.1, torsion_bar))

    # deep cantilever L / h = 2: 0.4 x 0.1 x 0.2, clamped on x = 0, end-face shear load
    def deep_beam(l0):
        return ([box((0, 0, 0), (0.4, 0.1, 0.2))],
                box((-4 * l0, 0, 0), (0, 0.1, 0.2)),
                [face_load((0.4 - l0, 0, 0), (0.4, 0.1, 0.2), [0, 0, -1000.0], "+x")])
    out.append(("deep_beam", 0.1, deep_beam))

    # slender cantilever L / h = 8: 0.8 x 0.1 x 0.1, clamped on x = 0, end-face shear load
    def slender_beam(l0):
        return ([box((0, 0, 0), (0.8, 0.1, 0.1))],
                box((-4 * l0, 0, 0), (0, 0.1, 0.1)),
                [face_load((0.8 - l0, 0, 0), (0.8, 0.1, 0.1), [0, 0, -100.0], "+x")])
    out.append(("slender_beam", 0.1, slender_beam))
    return out


def held_face(clamp, l0):
    """The clamped face of a builder's clamp block (4 l0 thick, outside the body): the body's
    layer of particles on it (a box) and the face's name ("-x" ... "+z")."""
    a = min(range(3), key=lambda t: abs(clamp["max"][t] - clamp["min"][t] - 4 * l0))
    lo, hi = list(clamp["min"]), list(clamp["max"])
    axis = "xyz"[a]
    if clamp["max"][a] <= 1e-12:  # the block lies below the face at 0
        lo[a], hi[a] = 0.0, l0
        return box(lo, hi), "-" + axis
    lo[a], hi[a] = clamp["min"][a] - l0, clamp["min"][a]
    return box(lo, hi), "+" + axis


def case_doc(name, l0, build, fit, clamp_kind="face"):
    """The analysis case; clamp_kind "face": the clamped face held (a face constraint on the
    body's layer there), "block": a block of fixed particles four layers thick outside it."""
    boxes, clamp, loads = build(l0)
    if clamp_kind == "face":
        layer, face = held_face(clamp, l0)
        lattice = boxes
        constraints = [{"region": {"box": layer}, "fix": ["x", "y", "z"], "face": face}]
    else:
        lattice = boxes + [clamp]
        constraints = [{"region": {"box": clamp}, "fix": ["x", "y", "z"]}]
    doc = {"name": name, "material": STEEL,
           "description": f"{name} as stated (clamp: {clamp_kind}, face loads)",
           "lattice": {"l0": l0, "boxes": lattice},
           "constraints": constraints,
           "loads": loads,
           "solver": {"strategy": "newton", "tolerance": 1e-9}}
    if fit == "quadratic":
        doc["lattice"]["fit"] = "quadratic"
    return doc


def order(e_coarse, e_fine):
    """Observed order of a halved spacing: log2 of the error ratio (None where undefined)."""
    if e_coarse is None or e_fine is None or e_fine == 0 or e_coarse / e_fine <= 0:
        return None
    return math.log2(e_coarse / e_fine)


def pct(v):
    return "" if v is None else f"{100 * v:+.2f} %"


def num(v, fmt="{:.2f}"):
    return "" if v is None else fmt.format(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hmps", default=os.path.join(HERE, "..", "build", "app", "hmps"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "results", "stated_suite"))
    ap.add_argument("--only", default="", help="comma-separated parts of case names")
    ap.add_argument("--json")
    ap.add_argument("--fits", default="linear,quadratic")
    ap.add_argument("--coarse", action="store_true")
    ap.add_argument("--check", action="store_true", help="with --coarse: the measured bounds")
    ap.add_argument("--clamp", choices=["face", "block"], default="face",
                    help="face: the clamped face held (default); block: fixed particles beyond it")
    a = ap.parse_args()
    if a.check and not a.coarse:
        sys.exit("stated_suite: --check needs --coarse (its bounds are against the 10-across FE)")
    os.makedirs(a.out, exist_ok=True)
    fits = a.fits.split(",")
    rows, failed = [], False
    head = "| case | particles across | l0 [m] | particles | " + " | ".join(
        f"hmps {f} fit / FE - 1 | order" for f in fits) + " |"
    print(head)
    print("|" + "---|" * (4 + 2 * len(fits)))
    for name, thin, build in shapes():
        if a.only and not any(part in name for part in a.only.split(",")):
            continue
        across = [5, 10] if a.coarse else [5, 10, 20]
        # the finest spacing's FE of the plate (368,000 voxels) is beyond this machine's
        # CalculiX in reasonable time: its reference is the 10-across grid
        if name == "plate_hole":
            across = [5, 10]
        spacings = [thin / k for k in across]
        fe = {}
        for k, l0 in zip(across[-2:], spacings[-2:]):
            fe[k], err = fe_compliance(write_case(case_doc(name, l0, build, "linear", a.clamp),
                                                  a.out, f"fe_{name}_{k}"), "faces")
            if fe[k] is None:
                print(f"| {name} | {k} | {l0:g} | FE failed: {err} |", flush=True)
                failed = True
        ref_k = across[-1]
        ref = fe.get(ref_k)
        if ref is None:
            continue
        errors = {f: [] for f in fits}
        for k, l0 in zip(across, spacings):
            cells, parts = [], None
            row = {"case": name, "across": k, "l0": l0, "fe_C_reference": ref,
                   "fe_reference_across": ref_k}
            for f in fits:
                stem = f"{name}_{k}_{f}"
                sm, err = analyze(a.hmps, write_case(case_doc(name, l0, build, f, a.clamp), a.out,
                                                     stem), os.path.join(a.out, stem))
                if sm is None:
                    failed = True
                    cells += [f"failed: {err}", ""]
                    errors[f].append(None)
                    continue
                c, parts = sm["compliance_J"], sm["particles"]
                e = c / ref - 1
                prev = errors[f][-1] if errors[f] else None
                o = order(abs(prev), abs(e)) if prev is not None else None
                errors[f].append(e)
                row[f"hmps_C_{f}"] = c
                row[f"error_{f}"] = e
                row[f"order_{f}"] = o
                cells += [pct(e), num(o)]
                bound = COARSE_CHECKS.get((name, k, f, a.clamp)) if a.check else None
                if bound is not None and not abs(e) <= bound:
                    failed = True
                    print(f"check failed: {name}, {k} across, {f} fit: error {100 * e:+.2f} % "
                          f"beyond {100 * bound:.1f} %", file=sys.stderr)
            row["particles"] = parts
            rows.append(row)
            print(f"| {name} | {k} | {l0:g} | {parts} | " + " | ".join(cells) + " |",
                  flush=True)
        if len(fe) == 2:
            k0, k1 = sorted(fe)
            print(f"| {name}: FE C3D8I {k0} across / {k1} across - 1 | "
                  f"{pct(fe[k0] / fe[k1] - 1)} (reference {ref:.6g} J) |", flush=True)
            rows.append({"case": name, "fe_C": fe, "fe_change": fe[k0] / fe[k1] - 1})
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
