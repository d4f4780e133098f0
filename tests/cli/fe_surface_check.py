#!/usr/bin/env python3
"""scripts/fe_surface.py against an exact solution: a closed, finely triangulated STL of a bar
n l0 long (Poisson's ratio 0, so uniaxial), its first voxel held by a constraint box, a total
force F along it on a load box over its last voxel: C = F^2 ((n - 2) + 1/3) l0 / (E A) (the held
voxel rigid, the n - 2 between carrying F, the last stretched by a uniform body force). Gmsh's
tetrahedra do not conform to the boxes' inner planes, so the check is to 2 %; the volume of the
mesh is the bar's to 1e-9. An STL in millimetres (summary.json "units": "mm") gives the same."""
import json
import os
import subprocess
import sys
import tempfile

from checks import Checks, bar_case

script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "fe_surface.py")
n, l0, E, F = 8, 0.1, 2.0e11, 1.0e4
case, exact = bar_case(n, l0, E, F)
check = Checks()


def box_stl(path, size, k, scale):
    """The box [0, size] as an ASCII STL, each face a grid of k cells per l0, outward normals."""
    tris = []
    for a in range(3):
        b, c = (a + 1) % 3, (a + 2) % 3
        nb, nc = round(size[b] / l0 * k), round(size[c] / l0 * k)
        for side in (0, 1):
            for i in range(nb):
                for j in range(nc):
                    def p(ii, jj):
                        q = [0.0, 0.0, 0.0]
                        q[a] = side * size[a]
                        q[b], q[c] = ii * size[b] / nb, jj * size[c] / nc
                        return [scale * v for v in q]
                    quad = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]
                    if side == 0:
                        quad.reverse()
                    tris += [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]
    with open(path, "w") as f:
        f.write("solid bar\n")
        for t in tris:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t:
                f.write(f"   vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}\n")
            f.write("  endloop\n endfacet\n")
        f.write("endsolid bar\n")


with tempfile.TemporaryDirectory() as tmp:
    for units, scale in (("m", 1.0), ("mm", 1e3)):
        d = os.path.join(tmp, units)
        os.makedirs(d)
        json.dump(case, open(os.path.join(d, "form_load.json"), "w"))
        json.dump({"units": units}, open(os.path.join(d, "summary.json"), "w"))
        box_stl(os.path.join(d, "form.stl"), [n * l0, l0, l0], 4, scale)
        r = subprocess.run([sys.executable, script, os.path.join(d, "form_load.json"),
                            "--size", str(l0 / 4)], capture_output=True, text=True)
        if r.returncode != 0:
            check(f"fe_surface ({units})", False, r.stderr.strip())
            continue
        out = json.loads(r.stdout)
        err = out["compliance"] / exact - 1
        check(f"bar in {units}: compliance", abs(err) < 0.02,
              f"{out['compliance']:.6e} J against {exact:.6e} J ({err:+.2%}), "
              f"{out['elements']} C3D10")
        check(f"bar in {units}: volume", abs(out["volume"] / (n * l0 ** 3) - 1) < 1e-9,
              f"{out['volume']:.12f} m3")
    # a load box that holds no material is an error, not a silent zero
    bad = dict(case, loads=[{"region": {"box": {"min": [2 * n * l0, 0, 0],
                                                "max": [3 * n * l0, l0, l0]}},
                             "force": [F, 0, 0]}])
    json.dump(bad, open(os.path.join(tmp, "m", "bad.json"), "w"))
    r = subprocess.run([sys.executable, script, os.path.join(tmp, "m", "bad.json")],
                       capture_output=True, text=True)
    check("empty load box refused", r.returncode != 0 and "/loads/0" in r.stderr,
          r.stderr.strip())
    # a face load (an analysis case's "face": "+x") has no smooth-surface meaning: refused
    face = dict(case, loads=[dict(case["loads"][0], face="+x")])
    json.dump(face, open(os.path.join(tmp, "m", "face.json"), "w"))
    r = subprocess.run([sys.executable, script, os.path.join(tmp, "m", "face.json")],
                       capture_output=True, text=True)
    check("face load refused", r.returncode != 0 and "/loads/0" in r.stderr, r.stderr.strip())
check.done()
