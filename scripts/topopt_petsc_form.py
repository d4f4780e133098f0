#!/usr/bin/env python3
"""A TopOpt_in_PETSc design as an hmps form, for the FE judge (scripts/fe_judge.py).

TopOpt_in_PETSc (Aage et al., github.com/topopt/TopOpt_in_PETSc, built beside the project, not
part of it) writes its designs to output_00000.dat (MPIIO: the hexahedral mesh, then per stored
iteration the nodal displacements and the cell fields x, xTilde, xPhys as float32). This reads
one stored iteration's xPhys, keeps the N densest voxels (N: an hmps form's particle count, so
that both designs have the same volume; ties broken by the voxel order) and writes a copy of an
hmps form's re-analysis JSON (material, constraints and loads kept; only lattice.boxes replaced:
one box per run of voxels along z), so that

    python3 scripts/fe_judge.py OUT.json --placement faces --domain DOMAIN.json

judges both designs alike. Usage:

    topopt_petsc_form.py output_00000.dat --iteration 40 --template FORM/form_edge.json \
        --particles 62908 --out simp_form.json
"""
import argparse
import array
import json
import math
import struct
import sys


def read_string(f):
    s = b""
    while True:
        c = f.read(1)
        if not c:
            sys.exit("topopt_petsc_form: the file ended inside a string")
        if c == b"\x01":
            return s.rstrip(b"\x00").decode("utf-8", errors="replace")
        s += c


def read(f, fmt):
    n = struct.calcsize(fmt)
    b = f.read(n)
    if len(b) != n:
        raise EOFError
    return struct.unpack(fmt, b)


def floats(f, n, code="f"):
    a = array.array(code)
    a.frombytes(f.read(a.itemsize * n))
    if len(a) != n:
        raise EOFError
    return a


def load(path, iteration):
    """Cell centroids (m, one (x, y, z) per cell) and xPhys of the stored iteration."""
    with open(path, "rb") as f:
        read_string(f)
        n_dom = read(f, "Q")[0]
        t = read(f, "Q" * 4 * n_dom)
        n_pts, n_cells = list(t[0:n_dom]), list(t[n_dom:2 * n_dom])
        n_pf, n_cf = list(t[2 * n_dom:3 * n_dom]), list(t[3 * n_dom:4 * n_dom])
        read(f, "Q")  # nodes per element
        read_string(f)
        cell_names = [x.strip() for x in read_string(f).split(",")]
        if "xPhys" not in cell_names:
            sys.exit("topopt_petsc_form: no xPhys cell field in %s (%s)" % (path, cell_names))
        k_phys = cell_names.index("xPhys")
        P = array.array("f")
        for d in range(n_dom):
            P.extend(floats(f, 3 * n_pts[d]))
        C = array.array("q")
        for d in range(n_dom):
            C.extend(floats(f, 8 * n_cells[d], "q"))
        f.read(16 * sum(n_cells))  # offsets and cell types
        centroids = []
        for c in range(len(C) // 8):
            nodes = C[8 * c:8 * c + 8]
            centroids.append(tuple(sum(P[3 * v + a] for v in nodes) / 8 for a in range(3)))
        stored = []
        while True:
            try:
                itr = read(f, "Q")[0]
            except EOFError:
                break
            stored.append(itr)
            rho = []
            for d in range(n_dom):
                f.read(4 * n_pts[d] * n_pf[d])
                cf = floats(f, n_cells[d] * n_cf[d])
                rho.extend(cf[k_phys * n_cells[d]:(k_phys + 1) * n_cells[d]])
            if itr == iteration:
                return centroids, rho
        sys.exit("topopt_petsc_form: iteration %d is not stored (stored: %s)" % (iteration, stored))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dat")
    ap.add_argument("--iteration", type=int, required=True)
    ap.add_argument("--template", required=True, help="an hmps form_<case>.json of the domain")
    ap.add_argument("--particles", type=int, required=True, help="voxels to keep")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    X, rho = load(a.dat, a.iteration)
    doc = json.load(open(a.template))
    l0 = doc["lattice"]["l0"]
    order = sorted(range(len(rho)), key=lambda c: (-rho[c], c))
    keep = [tuple(int(math.floor(v / l0 + 1e-6)) for v in X[c]) for c in order[:a.particles]]
    grey = sum(1 for r in rho if 0.1 < r < 0.9) / len(rho)
    # boxes: runs along z of kept voxels
    keys = sorted(keep)
    boxes = []
    i = 0
    while i < len(keys):
        x, y, z = keys[i]
        j = i
        while j + 1 < len(keys) and keys[j + 1] == (x, y, keys[j][2] + 1):
            j += 1
        boxes.append({"min": [x * l0, y * l0, z * l0],
                      "max": [(x + 1) * l0, (y + 1) * l0, (keys[j][2] + 1) * l0]})
        i = j + 1
    doc["name"] = "topopt_petsc_iteration_%d" % a.iteration
    doc["description"] = ("TopOpt_in_PETSc's xPhys at iteration %d thresholded to its %d densest "
                          "voxels (%.1f %% of the voxels grey, 0.1 < xPhys < 0.9), on the "
                          "re-analysis set-up of %s" % (a.iteration, a.particles, 100 * grey,
                                                       a.template))
    doc["lattice"]["boxes"] = boxes
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)
    print("topopt_petsc_form: %d voxels of %d kept (threshold xPhys %.3f, %.1f %% grey) -> %s"
          % (a.particles, len(rho), rho[order[a.particles - 1]], 100 * grey, a.out))


if __name__ == "__main__":
    main()
