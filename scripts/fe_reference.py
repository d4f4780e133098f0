#!/usr/bin/env python3
"""Continuum reference for the cantilever cases with CalculiX (Debian package calculix-ccx).

For a case JSON of cases/ (cantilever_L*_l0_*.json) the same continuum problem is solved with
20-node hexahedra (C3D20R): the beam 0 < x < L clamped on x = 0, the case's total load spread as a
uniform body force over the case's load slab L - l0 < x < L (where the particles carry it), and
the deflection averaged over the nodes of that slab (where the probe averages the particles).
Usage: fe_reference.py CASE.json [--elements-per-side N] -> prints JSON with the FE tip deflection.
"""
import json
import os
import subprocess
import sys
import tempfile


def solve(L, b, h, E, nu, force, slab, ex, n_side):
    nx = int(round(L / ex))
    ny = nz = n_side
    dx, dy, dz = L / nx, b / ny, h / nz
    nid = {}
    nodes = []

    def node(i, j, k):  # half-grid indices
        key = (i, j, k)
        if key not in nid:
            nid[key] = len(nodes) + 1
            nodes.append((i * dx / 2, j * dy / 2, k * dz / 2))
        return nid[key]

    corners = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
               (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
    edges = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
             (0, 4), (1, 5), (2, 6), (3, 7)]
    elems = []
    slab_elems = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                ci, cj, ck = 2 * i + 1, 2 * j + 1, 2 * k + 1
                cn = [(ci + a, cj + bb, ck + c) for a, bb, c in corners]
                conn = [node(*p) for p in cn]
                for a, bb in edges:
                    p = tuple((cn[a][t] + cn[bb][t]) // 2 for t in range(3))
                    conn.append(node(*p))
                elems.append(conn)
                if (i + 0.5) * dx > L - slab:
                    slab_elems.append(len(elems))
    vol = len(slab_elems) * dx * dy * dz
    with tempfile.TemporaryDirectory() as tmp:
        inp = os.path.join(tmp, "beam.inp")
        with open(inp, "w") as f:
            f.write("*NODE, NSET=NALL\n")
            for n, (x, y, z) in enumerate(nodes, 1):
                f.write(f"{n}, {x:.12e}, {y:.12e}, {z:.12e}\n")
            f.write("*ELEMENT, TYPE=C3D20R, ELSET=EALL\n")
            for e, conn in enumerate(elems, 1):
                f.write(f"{e}, " + ", ".join(map(str, conn[:15])) + ",\n" +
                        ", ".join(map(str, conn[15:])) + "\n")
            f.write("*ELSET, ELSET=SLAB\n")
            for a in range(0, len(slab_elems), 16):
                f.write(", ".join(map(str, slab_elems[a:a + 16])) + "\n")
            clamp = [n for (i, j, k), n in nid.items() if i == 0]
            f.write("*NSET, NSET=CLAMP\n")
            for a in range(0, len(clamp), 16):
                f.write(", ".join(map(str, clamp[a:a + 16])) + "\n")
            probe = [n for (i, j, k), n in nid.items() if i * dx / 2 >= L - slab - 1e-12]
            f.write("*NSET, NSET=PROBE\n")
            for a in range(0, len(probe), 16):
                f.write(", ".join(map(str, probe[a:a + 16])) + "\n")
            f.write(f"*MATERIAL, NAME=STEEL\n*ELASTIC\n{E}, {nu}\n*DENSITY\n1.0\n")
            f.write("*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n")
            f.write("*BOUNDARY\nCLAMP, 1, 3\n")
            f.write("*STEP\n*STATIC\n")
            # a body force per unit volume P / V_slab in -z, as gravity on density 1
            f.write(f"*DLOAD\nSLAB, GRAV, {force / vol:.12e}, 0., 0., -1.\n")
            f.write("*NODE PRINT, NSET=PROBE\nU\n*END STEP\n")
        subprocess.run(["ccx", "-i", "beam"], cwd=tmp, check=True, capture_output=True)
        w = []
        with open(os.path.join(tmp, "beam.dat")) as f:
            for line in f:
                parts = line.split()
                if len(parts) == 4:
                    try:
                        w.append(float(parts[3]))
                    except ValueError:
                        pass
    return sum(w) / len(w), len(elems)


def main():
    case = json.load(open(sys.argv[1]))
    n_side = int(sys.argv[sys.argv.index("--elements-per-side") + 1]) if "--elements-per-side" in sys.argv else 8
    l0 = case["lattice"]["l0"]
    box = case["lattice"]["boxes"][0]
    L, b, h = box["max"][0], box["max"][1], box["max"][2]
    E, nu = case["material"]["E"], case["material"]["poisson"]
    P = abs(case["loads"][0]["force"][2])
    ex = l0 / max(1, round(l0 / 0.002))  # element length along x: divides the load slab
    w, ne = solve(L, b, h, E, nu, P, l0, ex, n_side)
    print(json.dumps({"case": case["name"], "L": L, "l0": l0, "fe_tip_w": abs(w),
                      "elements": ne, "elements_per_side": n_side, "element_length_x": ex}))


if __name__ == "__main__":
    main()
