#!/usr/bin/env python3
"""Three domains a new user writes from docs/design-domain.md, end to end (issue 18): a 12 m
footbridge in millimetres with a non-design deck and a void duct, a table on four feet under
self-weight only, and an L-bracket from the user's own STL (mm) with bolt holes as void
cylinders (cases/domains/footbridge_mm.json, table_self_weight.json, l_bracket.json).

Each: the voxelize preview names every support and load with its particle count and force, and
gives an estimate; formfind exits 0; form.stl is smooth, closed, manifold, outward, without
self-intersections, every particle centre inside, in the domain's own units (STL header, and
its bounds those of the domain in that unit); OBJ/PLY/GLB/CSV/VTU read back (meshio); the shaded
PNGs show the form; report.html draws the form in headless Chromium without an error. And the
preview catches a wrong l0 (the unit factor: 10 mm for 100 mm) before anything is allocated.

Usage: user_domains.py HMPS CASES_DIR (exit 0: all checks pass; the failures on stderr)
"""
import json
import os
import re
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exports_check as ec  # noqa: E402  (the readers of the exports test)

HMPS, CASES = sys.argv[1], sys.argv[2]
ec.HMPS = HMPS
check = ec.check

DOMAINS = ["footbridge_mm", "table_self_weight", "l_bracket"]


def png_ink(path):
    """Share of the PNG's pixels that differ from its corner (background) colour."""
    import matplotlib.image as mpimg
    img = mpimg.imread(path)[:, :, :3]
    bg = img[0, 0]
    return float((abs(img - bg).sum(axis=2) > 0.05).mean())


def one(name, tmp):
    src = os.path.join(CASES, "domains", name + ".json")
    d = json.load(open(src))
    unit = d.get("units", "m")
    out = os.path.join(tmp, name)
    # the preview
    p = subprocess.run([HMPS, "voxelize", src, "--out", os.path.join(tmp, name + "_vox")],
                       capture_output=True, text=True)
    check(p.returncode == 0, "%s: voxelize exit %d: %s" % (name, p.returncode, p.stderr[-300:]))
    for k, s in enumerate(d["supports"]):
        m = re.search(r"support %s \(/supports/%d\): (\d+) particles" % (s["name"], k), p.stdout)
        check(m is not None and int(m.group(1)) > 0, "%s: preview of support %s" % (name, s["name"]))
    for c, lc in enumerate(d["load_cases"]):
        for k, _ in enumerate(lc["loads"]):
            check(re.search(r"load /load_cases/%d/loads/%d: \d+ particles, \(.*\) N each" % (c, k),
                            p.stdout) is not None, "%s: preview of load %d/%d" % (name, c, k))
        if lc.get("self_weight"):
            check("self-weight" in p.stdout and "N per particle" in p.stdout,
                  "%s: preview of the self-weight" % name)
    check("formfind estimate: about" in p.stdout, "%s: preview estimate" % name)
    check(("l0 %g %s" % (d["l0"], unit)) in p.stdout, "%s: preview states l0 in %s" % (name, unit))
    # the preview's picture: loads red (none under self-weight alone), supports blue (the
    # bracket's bolts sit on its back, out of the iso view)
    import matplotlib.image as mpimg
    img = mpimg.imread(os.path.join(tmp, name + "_vox", "domain.png"))[:, :, :3]
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    red = float(((r > 0.15) & (r > 1.8 * g) & (r > 1.8 * b)).mean())  # by hue, any shade
    blue = float(((b > 0.15) & (b > 1.8 * g) & (b > 1.8 * r)).mean())
    explicit = any(lc["loads"] for lc in d["load_cases"])
    check(png_ink(os.path.join(tmp, name + "_vox", "domain.png")) > 0.1 and
          (red > 1e-3) == explicit and (blue > 1e-4 or name == "l_bracket"),
          "%s: domain.png: red %.4f (explicit loads: %s), blue %.4f" % (name, red, explicit, blue))
    # the domain's roles and supports drawn from outside (shaded cubes, every layer's surface)
    for field in ("role", "fixed"):
        png = os.path.join(tmp, "%s_%s.png" % (name, field))
        p = subprocess.run([HMPS, "picture", os.path.join(tmp, name + "_vox", "particles.vtu"),
                            "--field", field, "--out", png], capture_output=True, text=True)
        check(p.returncode == 0 and png_ink(png) > 0.03,
              "%s: picture --field %s: exit %d %s" % (name, field, p.returncode, p.stderr[-200:]))
    # the run
    ec.run(src, out)
    if ec.problems:
        return
    s = json.load(open(os.path.join(out, "summary.json")))
    mesh = s["mesh"]
    check(s["units"] == unit and mesh["length_unit"] == unit, "%s: summary units" % name)
    check(mesh["style"] == "smooth" and mesh["closed"] and mesh["manifold"] and mesh["outward"]
          and not mesh["self_intersecting"] and mesh["particles_outside"] == 0 and
          mesh["written"], "%s: form.stl checks %s" % (name, mesh))
    with open(os.path.join(out, "form.stl"), "rb") as f:
        header = f.read(80).decode("ascii", "replace")
    check(("units " + unit) in header, "%s: STL header %r" % (name, header))
    bounds = ec.examine(out, 1000.0 if unit == "mm" else 1.0)
    # the form lies in the domain's box, in the domain's unit (not 1000 x off)
    boxes = [b["box"] for b in d["bodies"] if "box" in b and b.get("role", "design") != "void"]
    if boxes:
        hi = max(max(b["max"]) for b in boxes)
        check(0.5 * hi < bounds[1].max() < hi + d["l0"],
              "%s: form.obj reaches %g, the domain %g %s" % (name, bounds[1].max(), hi, unit))
    for view in ("iso", "side", "plan"):
        ink = png_ink(os.path.join(out, "form_%s.png" % view))
        check(ink > 0.03, "%s: form_%s.png shows almost nothing (%.3f)" % (name, view, ink))
    # the last frame as cubes from each view, and as flat squares (cube size from the lattice)
    frame = sorted(f for f in os.listdir(out) if f.startswith("frame_"))[-1]
    for view in ("iso", "side", "plan", "z"):
        png = os.path.join(tmp, "%s_frame_%s.png" % (name, view))
        p = subprocess.run([HMPS, "picture", os.path.join(out, frame), "--view", view,
                            "--out", png], capture_output=True, text=True)
        check(p.returncode == 0 and png_ink(png) > 0.03 and
              ("of size %g," % d["l0"]) in p.stderr,
              "%s: picture of %s --view %s: exit %d %s" % (name, frame, view, p.returncode,
                                                         p.stderr[-200:]))
    drawn = ec.browse(out)
    print("%s: %s after %d iterations, %d particles, %d triangles in %s, report drew %s px" %
          (name, s["status"], s["iterations"], s["particles"], mesh["triangles"], unit, drawn))


def wrong_l0(tmp):
    """The commonest mistake, l0 off by the unit factor: refused before allocating."""
    d = json.load(open(os.path.join(CASES, "domains", "footbridge_mm.json")))
    d["l0"] = 10  # meant 100 mm
    d["bodies"] = [b for b in d["bodies"] if "stl" not in b]
    f = os.path.join(tmp, "wrong_l0.json")
    json.dump(d, open(f, "w"))
    p = subprocess.run([HMPS, "voxelize", f, "--out", os.path.join(tmp, "wrong")],
                       capture_output=True, text=True)
    check(p.returncode == 2 and "l0" in p.stderr and "--max-particles" in p.stderr and
          not os.path.exists(os.path.join(tmp, "wrong")),
          "wrong l0 not caught: exit %d %s" % (p.returncode, p.stderr[-300:]))


def main():
    tmp = tempfile.mkdtemp(prefix="hmps-user-")
    for name in DOMAINS:
        one(name, tmp)
    wrong_l0(tmp)
    if ec.problems:
        print("\n".join(ec.problems), file=sys.stderr)
        sys.exit(1)
    print("user domains: all checks pass")


main()
