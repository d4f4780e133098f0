#!/usr/bin/env python3
"""Continuum-FE judge of a form's exported surface: the closed STL that hmps formfind writes
(form.stl, the smooth surface an architect builds) is meshed by Gmsh (Debian package gmsh) into
10-node tetrahedra, and the compliance f . u of the form's re-analysis case (form_<case>.json:
its supports and loads in hmps's placement) is computed by CalculiX (calculix-ccx), C3D10.

Placement, as fe_judge.py --placement particles has it on the voxels:
  supports  every node inside a constraint box is fixed in the box's components (the re-analysis
            JSON lists one box per supported particle column, so the supported material is held);
  loads     each load box's force is a uniform body force over the tetrahedra whose centroid lies
            inside it (consistent nodal loads of the 10-node tetrahedron: -1/20 per corner, 1/5
            per edge midpoint); a load box with no tetrahedron is an error.
Box regions only; a face load or face constraint (on a voxel face, which the smooth surface does
not have) is refused: fe_judge.py judges those.
Where --refine of fe_judge.py measures the staircase of the voxels, this measures the body with
the surface that is exported. Lengths: the re-analysis JSON is in metres; the STL is in the
domain's units, read from summary.json beside it (mm: scaled by 1e-3).
Usage: fe_surface.py FORM.json [--stl FILE] [--size H] [--solver auto|direct|iterative]
       (H: largest element edge [m], default l0; the surface's own triangles set the size near
       it; a large surface can be coarsened first: hmps mesh RESULT --remesh EDGE --out FILE)
Prints one JSON object.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

from fe_judge import AXES, particles_of, run_ccx, write_step  # the same directory
CORNER, MIDPOINT = -1 / 20, 1 / 5


def inside(p, box, tol):
    return all(box["min"][a] - tol <= p[a] <= box["max"][a] + tol for a in range(3))


def read_inp(path):
    """Nodes {id: [x, y, z]} and C3D10 connectivities of a Gmsh Abaqus deck."""
    nodes, elems, mode, pending = {}, [], None, []
    for line in open(path):
        if line.startswith("*"):
            u = line.upper()
            mode = "n" if u.startswith("*NODE") else ("e" if "C3D10" in u else None)
            continue
        if mode == "n":
            p = line.split(",")
            nodes[int(p[0])] = [float(v) for v in p[1:4]]
        elif mode == "e":
            pending += [int(v) for v in line.strip().rstrip(",").split(",") if v.strip()]
            if len(pending) >= 11:  # id and ten nodes, possibly over two lines
                elems.append(pending[1:11])
                pending = []
    return nodes, elems


def check_regions(doc):
    """Box regions only, and no face loads or face constraints (those act on a voxel face,
    which a smooth surface does not have: fe_judge.py judges them)."""
    for key in ("constraints", "loads"):
        for i, item in enumerate(doc.get(key, [])):
            if "face" in item:
                sys.exit(f"fe_surface: /{key}/{i}: a face {key[:-1]} acts on a voxel face, "
                         "which the smooth surface does not have (scripts/fe_judge.py judges it)")
            if "box" not in item.get("region", {}):
                sys.exit(f"fe_surface: /{key}/{i}/region: only box regions are supported")


def solve(doc, stl, size, scale, solver="auto"):
    check_regions(doc)
    l0 = doc["lattice"]["l0"]
    tol = 1e-9 * l0
    with tempfile.TemporaryDirectory() as tmp:
        geo = os.path.join(tmp, "form.geo")
        with open(geo, "w") as f:
            f.write(f'Merge "{os.path.abspath(stl)}";\nSurface Loop(1) = {{1}};\n'
                    f"Volume(1) = {{1}};\nMesh.ElementOrder = 2;\n"
                    f"Mesh.CharacteristicLengthMax = {size / scale:.12e};\n")
        inp = os.path.join(tmp, "mesh.inp")
        g = subprocess.run(["gmsh", geo, "-3", "-format", "inp", "-o", inp], capture_output=True,
                           text=True)
        if g.returncode != 0 or not os.path.exists(inp):
            sys.exit("fe_surface: gmsh failed:\n" + g.stdout[-2000:] + g.stderr[-2000:])
        nodes, elems = read_inp(inp)
        if not elems:
            sys.exit("fe_surface: gmsh made no tetrahedron of " + stl)
        for k in nodes:
            nodes[k] = [scale * v for v in nodes[k]]
        used = sorted({n for e in elems for n in e})
        fixed = {}
        for c in doc["constraints"]:
            dofs = {AXES[a] + 1 for a in c["fix"]}
            for n in used:
                if inside(nodes[n], c["region"]["box"], tol):
                    fixed.setdefault(n, set()).update(dofs)
        # element volumes and centroids (the corners are the first four nodes)
        vol, cen = [], []
        for e in elems:
            c = [nodes[n] for n in e[:4]]
            d = [[c[k][a] - c[0][a] for a in range(3)] for k in (1, 2, 3)]
            det = (d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) -
                   d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                   d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]))
            vol.append(abs(det) / 6)
            cen.append([sum(c[k][a] for k in range(4)) / 4 for a in range(3)])
        forces = {}
        for i, ld in enumerate(doc["loads"]):
            sel = [k for k in range(len(elems)) if inside(cen[k], ld["region"]["box"], tol)]
            v = sum(vol[k] for k in sel)
            if not sel or v <= 0:
                sys.exit(f"fe_surface: /loads/{i}: no tetrahedron of the surface's mesh lies in "
                         "its box")
            for k in sel:
                for j, n in enumerate(elems[k]):
                    w = (CORNER if j < 4 else MIDPOINT) * vol[k] / v
                    acc = forces.setdefault(n, [0.0, 0.0, 0.0])
                    for a in range(3):
                        acc[a] += w * ld["force"][a]
        m = doc["material"]
        deck = os.path.join(tmp, "form.inp")
        with open(deck, "w") as f:
            f.write("*NODE, NSET=NALL\n")
            for n in used:
                f.write(f"{n}, {nodes[n][0]:.12e}, {nodes[n][1]:.12e}, {nodes[n][2]:.12e}\n")
            f.write("*ELEMENT, TYPE=C3D10, ELSET=EALL\n")
            for i, e in enumerate(elems, 1):
                f.write(f"{i}, " + ", ".join(map(str, e)) + "\n")
            f.write("*MATERIAL, NAME=M\n*ELASTIC\n"
                    f"{m['E']:.12e}, {m['poisson']}\n*SOLID SECTION, ELSET=EALL, MATERIAL=M\n")
            # the direct solver below 300,000 nodes; above, the iterative one keeps a form of
            # 10^6 nodes within a few GB
            iterative = solver == "iterative" or (solver == "auto" and len(used) > 300000)
            write_step(f, fixed, forces,
                       "*STATIC" + (", SOLVER=ITERATIVE CHOLESKY" if iterative else ""))
        compliance = run_ccx(tmp, forces, "fe_surface")
    voxels = len(particles_of(doc)[1])
    return {"compliance": compliance, "elements": len(elems), "nodes": len(used),
            "volume": sum(vol), "voxel_volume": voxels * l0 ** 3, "fixed_nodes": len(fixed),
            "loaded_nodes": len(forces)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("form", help="a form's re-analysis JSON (form_<case>.json)")
    ap.add_argument("--stl", help="the surface (default: form.stl beside the JSON)")
    ap.add_argument("--size", type=float, help="largest element edge [m] (default: l0)")
    ap.add_argument("--solver", choices=["auto", "direct", "iterative"], default="auto",
                    help="CalculiX's solver (auto: direct up to 300,000 nodes)")
    a = ap.parse_args()
    doc = json.load(open(a.form))
    here = os.path.dirname(os.path.abspath(a.form))
    stl = a.stl or os.path.join(here, "form.stl")
    if not os.path.exists(stl):
        sys.exit(f"fe_surface: no surface {stl}")
    scale = 1.0
    summary = os.path.join(os.path.dirname(os.path.abspath(stl)), "summary.json")
    if os.path.exists(summary) and json.load(open(summary)).get("units") == "mm":
        scale = 1e-3
    size = a.size if a.size else doc["lattice"]["l0"]
    if not size > 0:
        sys.exit("fe_surface: --size must be positive")
    out = {"form": a.form, "stl": stl, "element": "C3D10", "size": size}
    out.update(solve(doc, stl, size, scale, a.solver))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
