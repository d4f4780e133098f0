#!/usr/bin/env python3
"""scripts/topopt_petsc_form.py on a synthetic TopOpt_in_PETSc output file: a 4 x 2 x 2 mesh of
cubes of edge h with a known xPhys at two stored iterations; the N densest voxels of the requested
one must come back as boxes (runs along z), and a missing iteration must be refused."""
import json
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "topopt_petsc_form.py")


def write_dat(path, h, nx, ny, nz, fields):
    """MPIIO layout: strings end in 0x01; one domain; points, connectivity, offsets, types, then
    per stored iteration its number and the point and cell fields (float32)."""
    pts = [(i * h, j * h, k * h) for k in range(nz + 1) for j in range(ny + 1) for i in range(nx + 1)]
    idx = lambda i, j, k: (k * (ny + 1) + j) * (nx + 1) + i
    cells = []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                cells.append([idx(i + a, j + b, k + c) for c in (0, 1) for b in (0, 1) for a in (0, 1)])
    with open(path, "wb") as f:
        f.write(b"TopOpt result version 1.1\x00\x01")
        f.write(struct.pack("Q", 1))
        f.write(struct.pack("QQQQ", len(pts), len(cells), 3, 3))
        f.write(struct.pack("Q", 8))
        f.write(b"ux, uy, uz\x01")
        f.write(b"x, xTilde, xPhys\x01")
        for p in pts:
            f.write(struct.pack("fff", *p))
        for c in cells:
            f.write(struct.pack("8q", *c))
        f.write(struct.pack("%dq" % len(cells), *[8 * (e + 1) for e in range(len(cells))]))
        f.write(struct.pack("%dq" % len(cells), *[12] * len(cells)))
        for itr, rho in fields:
            f.write(struct.pack("Q", itr))
            f.write(struct.pack("%df" % (3 * len(pts)), *([0.0] * (3 * len(pts)))))
            for name in ("x", "xTilde"):
                f.write(struct.pack("%df" % len(cells), *([0.5] * len(cells))))
            f.write(struct.pack("%df" % len(cells), *rho))
    return cells


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        h, nx, ny, nz = 0.25, 4, 2, 2
        n = nx * ny * nz
        # cell c = (k * ny + j) * nx + i; iteration 7: a bar along x at j = 0, k = 0 and 1
        dense = [((c // nx) % ny == 0) for c in range(n)]
        rho7 = [0.9 if d else 0.1 for d in dense]
        rho7[0] = 0.95
        dat = os.path.join(tmp, "output.dat")
        write_dat(dat, h, nx, ny, nz, [(3, [0.5] * n), (7, rho7)])
        template = os.path.join(tmp, "form.json")
        json.dump({"name": "t", "material": {"E": 1, "poisson": 0.3, "density": 1},
                   "lattice": {"l0": h, "boxes": []}, "constraints": [], "loads": []},
                  open(template, "w"))
        out = os.path.join(tmp, "simp.json")
        r = subprocess.run([sys.executable, SCRIPT, dat, "--iteration", "7", "--template", template,
                            "--particles", "8", "--out", out], capture_output=True, text=True)
        if r.returncode != 0:
            print("FAIL: exit", r.returncode, r.stderr)
            return 1
        boxes = json.load(open(out))["lattice"]["boxes"]
        vox = set()
        for b in boxes:
            lo = [round(v / h) for v in b["min"]]
            hi = [round(v / h) for v in b["max"]]
            for i in range(lo[0], hi[0]):
                for j in range(lo[1], hi[1]):
                    for k in range(lo[2], hi[2]):
                        vox.add((i, j, k))
        want = {(i, 0, k) for i in range(nx) for k in range(nz)}
        if vox != want:
            print("FAIL: voxels", sorted(vox), "want", sorted(want))
            failures += 1
        if len(boxes) != nx:  # one run along z per (i, j)
            print("FAIL: %d boxes, want %d" % (len(boxes), nx))
            failures += 1
        r = subprocess.run([sys.executable, SCRIPT, dat, "--iteration", "5", "--template", template,
                            "--particles", "8", "--out", out], capture_output=True, text=True)
        if r.returncode == 0 or "not stored" not in r.stderr + r.stdout:
            print("FAIL: a missing iteration was accepted:", r.returncode, r.stderr)
            failures += 1
    print("topopt_form_check: %s" % ("ok" if failures == 0 else "%d failures" % failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
