#!/usr/bin/env python3
"""scripts/fe_judge.py --refine against an exact solution: a bar of n voxels (Poisson's ratio 0,
so uniaxial), its first voxel clamped (every node of it fixed: the particles placement), a total
force F along it on its last voxel. In the continuum the clamped voxel is rigid, the n - 2 voxels
between carry F, and the last voxel, loaded by a uniform body force, stretches by a quadratic
field whose mean is F l0 / (3 E A): C = F^2 ((n - 2) + 1/3) l0 / (E A).
- C3D8I, one element per voxel: the last voxel's 1/8-per-corner shares give (n - 2 + 1/4) l0;
  refined, the error falls as 1/N^2 (linear elements, consistent loads).
- C3D20R, refined: the field is quadratic, so the answer is exact; a wrong consistent share
  (the serendipity corner -1/8, edge midpoint 1/6) fails this.
- A faces placement with --refine is refused (a line load or a clamp edge is singular).
- Self-weight of a domain's load case (faces placement): a 2 x 2 voxel bar hanging along z from its
  clamped top face under its own weight alone, C = (rho g)^2 A (L^3 / 3 - n l0^3 / 12) / E for
  linear elements with consistent loads (nodally exact; each element's interpolation of the
  parabola misses rho g l0^3 / (12 E) of the mean displacement), 1 - 1 / (4 n^2) of the exact
  (rho g)^2 A L^3 / (3 E); a judge that drops the self-weight finds no loaded node."""
import json
import os
import subprocess
import sys
import tempfile

from checks import Checks, bar_case

judge = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "fe_judge.py")
n, l0, E, F = 8, 0.1, 2.0e11, 1.0e4
case, exact = bar_case(n, l0, E, F)
check = Checks()


def judge_of(path, *args):
    r = subprocess.run([sys.executable, judge, path, "--placement", "particles", *args],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("fe_judge failed: " + r.stderr)
    return json.loads(r.stdout)


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "bar.json")
    json.dump(case, open(path, "w"))
    errs = []
    for refine in (1, 2, 3):
        c = judge_of(path, "--refine", str(refine))["compliance"]
        errs.append(c / exact - 1)
        if refine == 1:
            want = F * F * (n - 2 + 0.25) * l0 / (E * l0 * l0) / exact - 1
            check("C3D8I, one per voxel", abs(errs[0] - want) < 1e-6,
                  f"{errs[0]:+.3e} against {want:+.3e}")
    check("C3D8I refined: stiffer than exact, error falling as 1/N^2",
          all(e < 0 for e in errs) and abs(errs[1]) < 0.3 * abs(errs[0]) and
          abs(errs[2]) < 0.6 * abs(errs[1]), ", ".join(f"{e:+.3e}" for e in errs))
    c20 = judge_of(path, "--refine", "2", "--c3d20r")["compliance"]
    check("C3D20R refined: exact for the quadratic field", abs(c20 / exact - 1) < 1e-6,
          f"{c20 / exact - 1:+.3e}")
    r = subprocess.run([sys.executable, judge, path, "--placement", "faces", "--refine", "2"],
                       capture_output=True, text=True)
    check("faces placement with --refine refused", r.returncode != 0 and "--refine" in r.stderr,
          r.stderr.strip())
    # the hanging bar: 2 x 2 x n voxels along z (a support box one voxel wide would be thin
    # against x and y too), a domain clamping the top face, self-weight only
    hang = dict(case)
    hang["lattice"] = {"l0": l0, "boxes": [{"min": [0, 0, 0], "max": [2 * l0, 2 * l0, n * l0]}]}
    path = os.path.join(tmp, "hang.json")
    json.dump(hang, open(path, "w"))
    domain = {"units": "m", "supports": [{"region": {"box": {"min": [0, 0, (n - 1) * l0],
                                                             "max": [2 * l0, 2 * l0, n * l0]}},
                                          "fix": ["x", "y", "z"]}],
              "load_cases": [{"name": "own", "loads": [], "self_weight": True}]}
    dpath = os.path.join(tmp, "hang_domain.json")
    json.dump(domain, open(dpath, "w"))
    r = subprocess.run([sys.executable, judge, path, "--placement", "faces", "--domain", dpath],
                       capture_output=True, text=True)
    rho_g, L, A = 7850 * 9.81, n * l0, 4 * l0 * l0
    want = rho_g ** 2 * A * (L ** 3 / 3 - n * l0 ** 3 / 12) / E
    got = json.loads(r.stdout)["compliance"] if r.returncode == 0 else float("nan")
    check("self-weight of the domain's load case (faces)", abs(got / want - 1) < 1e-6,
          f"{got:.6e} against {want:.6e} ({r.stderr.strip()})")
check.done()
