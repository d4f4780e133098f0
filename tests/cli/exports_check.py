#!/usr/bin/env python3
"""The exports of a form-finding run, read back by independent readers: meshio (Debian's
python3-meshio) for STL, OBJ, PLY and the VTU frames; ParaView (Debian's pvpython, through
paraview_read.py) for all of them, the glTF binary and form.pvd included; the glTF 2.0 binary
also checked against the specification by hand (chunks, views, accessors, bounds, indices). The same small domain in
metres and in millimetres: every length of the mm run is 1000 times the m run's.

Usage: exports_check.py HMPS DATA_DIR (exit 0: all checks pass; the failures on stderr)
"""
import csv
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

# HMPS and DATA from the command line; tests/cli/user_domains.py imports the checks and sets them
HMPS, DATA = (sys.argv[1], sys.argv[2]) if __name__ == "__main__" else (None, None)
problems = []


def check(ok, what):
    if not ok:
        problems.append(what)
    return ok


def run(domain, out):
    p = subprocess.run([HMPS, "formfind", domain, "--out", out, "--quiet", "--threads", "2"],
                       capture_output=True, text=True)
    check(p.returncode == 0, "formfind %s: exit %d: %s" % (domain, p.returncode, p.stderr[-400:]))


def read_glb(path):
    b = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", b, 0)
    check(magic == 0x46546C67 and version == 2, "glb: magic/version")
    check(length == len(b), "glb: header length %d, file %d" % (length, len(b)))
    jlen, jtype = struct.unpack_from("<II", b, 12)
    check(jtype == 0x4E4F534A and jlen % 4 == 0, "glb: JSON chunk")
    doc = json.loads(b[20:20 + jlen].decode("utf-8"))
    blen, btype = struct.unpack_from("<II", b, 20 + jlen)
    check(btype == 0x004E4942 and blen % 4 == 0, "glb: BIN chunk")
    binary = b[28 + jlen:28 + jlen + blen]
    check(len(binary) == blen == doc["buffers"][0]["byteLength"], "glb: buffer length")
    check(doc["asset"]["version"] == "2.0", "glb: asset version")
    sizes = {5126: 4, 5125: 4}
    comps = {"VEC3": 3, "SCALAR": 1}
    arrays = []
    for a in doc["accessors"]:
        v = doc["bufferViews"][a["bufferView"]]
        n = a["count"] * comps[a["type"]]
        check(v["byteOffset"] % 4 == 0, "glb: view alignment")
        check(v["byteOffset"] + n * sizes[a["componentType"]] <= len(binary) and
              n * sizes[a["componentType"]] <= v["byteLength"], "glb: accessor beyond its view")
        fmt = "<%d%s" % (n, "f" if a["componentType"] == 5126 else "I")
        arrays.append(struct.unpack_from(fmt, binary, v["byteOffset"]))
    prim = doc["meshes"][0]["primitives"][0]
    pos = arrays[prim["attributes"]["POSITION"]]
    idx = arrays[prim["indices"]]
    acc = doc["accessors"][prim["attributes"]["POSITION"]]
    nv = len(pos) // 3
    check(max(idx) < nv and min(idx) >= 0, "glb: an index beyond the vertices")
    for axis in range(3):
        c = pos[axis::3]
        check(abs(min(c) - acc["min"][axis]) < 1e-6 and abs(max(c) - acc["max"][axis]) < 1e-6,
              "glb: POSITION min/max differ from the data")
    if "COLOR_0" in prim["attributes"]:
        col = arrays[prim["attributes"]["COLOR_0"]]
        check(len(col) == len(pos) and 0 <= min(col) and max(col) <= 1, "glb: COLOR_0")
    return nv, len(idx) // 3, acc["min"], acc["max"]


def browse(out):
    """report.html in headless Chromium (Debian's chromium-headless-shell, software WebGL): the
    page loads from the file alone, its viewer reports no error and draws the form."""
    page = os.path.join(out, "report.html")
    html = open(page, encoding="utf-8").read()
    check(re.search(r'<script[^>]+src=|<link[^>]+href=["\']http', html) is None,
          "report.html loads something from outside")
    exe = shutil.which("chromium-headless-shell") or shutil.which("chromium")
    if not check(exe is not None, "no headless Chromium (scripts/setup.sh installs it)"):
        return
    p = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-dev-shm-usage",
                        "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                        "--window-size=1200,900", "--virtual-time-budget=30000", "--dump-dom",
                        "file://" + os.path.abspath(page)],
                       capture_output=True, text=True, timeout=180)
    tag = re.search(r'<div id="status"[^>]*>', p.stdout)
    if not check(tag is not None, "report.html: no status in the page (%s)" % p.stderr[-300:]):
        return
    drawn = int(re.search(r'data-drawn="(\d+)"', tag.group(0)).group(1))
    errors = int(re.search(r'data-errors="(\d+)"', tag.group(0)).group(1))
    check(errors == 0, "report.html: %d viewer errors: %s" %
          (errors, re.findall(r'viewer errors: [^<]*', p.stdout)))
    check(drawn > 0.05 * 1100 * 560, "report.html: the 3-D view drew only %d pixels" % drawn)
    return drawn


def screenshot_matches(out, reference, tmp):
    """report.html's first screen in headless Chromium against a stored screenshot: both
    reduced to 24 x 18 blocks of mean grey, the mean difference below 4 % of full scale (the
    3-D view, its glyphs and the layout; the text of timings changes from run to run). Writes
    the reference when HMPS_UPDATE_SCREENSHOT=1 (then check the picture by eye)."""
    import matplotlib.image as mpimg
    exe = shutil.which("chromium-headless-shell") or shutil.which("chromium")
    if exe is None:
        return None
    shot = os.path.join(tmp, "report_screenshot.png")
    subprocess.run([exe, "--headless", "--no-sandbox", "--disable-dev-shm-usage",
                    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                    "--window-size=1200,900", "--virtual-time-budget=30000", "--hide-scrollbars",
                    "--screenshot=" + shot, "file://" + os.path.abspath(os.path.join(out, "report.html"))],
                   capture_output=True, text=True, timeout=180)
    if not check(os.path.exists(shot), "report.html: no screenshot"):
        return None
    if os.environ.get("HMPS_UPDATE_SCREENSHOT") == "1":
        shutil.copy(shot, reference)

    def blocks(path):
        img = mpimg.imread(path)[:, :, :3].mean(axis=2)
        h, w = img.shape
        img = img[:h - h % 18, :w - w % 24]
        return img.reshape(18, img.shape[0] // 18, 24, img.shape[1] // 24).mean(axis=(1, 3))
    a, b = blocks(shot), blocks(reference)
    diff = float(abs(a - b).mean())
    check(diff < 0.04, "report.html's screenshot differs from %s by %.3f (mean grey of 24 x 18 "
          "blocks; the screenshot: %s)" % (reference, diff, shot))
    return diff


def paraview(out, s, stl_bounds, frame):
    """Every export opened by ParaView's readers (pvpython): counts, bounds, arrays and the area
    of Integrate Variables against the run's summary and meshio's bounds."""
    exe = shutil.which("pvpython")
    if not check(exe is not None, "no pvpython (scripts/setup.sh --tests installs python3-paraview)"):
        return
    files = ["form.stl", "form.obj", "form.ply", "form.glb", frame, "form.pvd"]
    p = subprocess.run([exe, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                          "paraview_read.py")] + files,
                       cwd=out, capture_output=True, text=True, timeout=300)
    if not check(p.returncode == 0, "pvpython: exit %d: %s" % (p.returncode, p.stderr[-400:])):
        return
    got = json.loads(p.stdout.strip().splitlines()[-1])
    mesh = s["mesh"]
    for f in files[:4]:
        r = got.get(f)
        if not check(r is not None, "ParaView has no reader for %s" % f):
            continue
        check(r["points"] == mesh["vertices"] and r["cells"] == mesh["triangles"],
              "ParaView read %s as %d points and %d cells; summary.json: %d vertices, %d triangles"
              % (f, r["points"], r["cells"], mesh["vertices"], mesh["triangles"]))
        f_m = {"m": 1.0, "mm": 1e-3}[s["units"]] if f == "form.glb" else 1.0  # glTF: metres
        check(r["area"] is not None and abs(r["area"] / f_m**2 / mesh["area"] - 1) < 1e-6,
              "ParaView's area of %s is %s, summary.json's %g" % (f, r["area"], mesh["area"]))
        lo, hi = r["bounds"][0::2], r["bounds"][1::2]
        if f == "form.glb":  # y up (x, z, -y of the STL)
            lo, hi = ([lo[0] / f_m, -hi[2] / f_m, lo[1] / f_m],
                      [hi[0] / f_m, -lo[2] / f_m, hi[1] / f_m])
        d = max(max(abs(lo[a] - stl_bounds[0][a]), abs(hi[a] - stl_bounds[1][a]))
                for a in range(3))
        check(d < 1e-3 * s["l0"], "ParaView's bounds of %s differ from meshio's form.stl by %g"
              % (f, d))
    for f in files[4:]:
        r = got.get(f)
        if not check(r is not None and r["class"] == "vtkUnstructuredGrid",
                     "ParaView did not read %s as an unstructured grid: %s" % (f, r)):
            continue
        check({"displacement", "von_mises", "buckling_indicator"} <= set(r["point_arrays"]),
              "ParaView's %s lacks the frame fields: %s" % (f, r["point_arrays"]))
        check(r["points"] == r["cells"] > 0, "ParaView's %s: %d points, %d vertex cells"
              % (f, r["points"], r["cells"]))
    check(got[frame]["points"] == s["particles"], "ParaView's last frame: %d points for %d "
          "particles" % (got[frame]["points"], s["particles"]))


def examine(out, unit_factor):
    """Reads every export of the run in `out`; returns the bounds of form.obj."""
    import meshio
    s = json.load(open(os.path.join(out, "summary.json")))
    tris = s["mesh"]["triangles"]
    check(s["mesh"]["length_unit"] == s["units"], "summary: mesh length_unit")
    for f in s["exports"]:
        check(os.path.exists(os.path.join(out, f)), "summary names %s, which is missing" % f)
    bounds = {}
    for f in ("form.stl", "form.obj", "form.ply"):
        m = meshio.read(os.path.join(out, f))
        t = sum(len(c.data) for c in m.cells if c.type == "triangle")
        check(t == tris, "%s: %d triangles, summary.json says %d" % (f, t, tris))
        bounds[f] = (m.points.min(axis=0), m.points.max(axis=0))
        if f == "form.ply":
            vm = m.point_data.get("von_mises")
            if check(vm is not None, "form.ply: no von_mises per vertex"):
                check(len(vm) == len(m.points) and float(vm.min()) >= 0 and
                      float(vm.max()) > 0, "form.ply: von_mises values")
    for f in ("form.obj", "form.ply"):
        d = abs(bounds[f][0] - bounds["form.stl"][0]).max() + \
            abs(bounds[f][1] - bounds["form.stl"][1]).max()
        check(d < 1e-4 * unit_factor, "%s and form.stl differ in their bounds by %g" % (f, d))
    nv, nt, lo, hi = read_glb(os.path.join(out, "form.glb"))
    check(nt == tris, "form.glb: %d triangles, summary.json says %d" % (nt, tris))
    # glTF is in metres
    for a in range(3):
        check(abs(lo[a] * unit_factor - bounds["form.stl"][0][a]) < 1e-3 * unit_factor and
              abs(hi[a] * unit_factor - bounds["form.stl"][1][a]) < 1e-3 * unit_factor,
              "form.glb: not in metres")
    with open(os.path.join(out, "particles.csv")) as f:
        rows = list(csv.DictReader(f))
    unit = s["units"]
    check(list(rows[0].keys())[:3] == ["x_" + unit, "y_" + unit, "z_" + unit] and
          "von_mises_Pa" in rows[0], "particles.csv: header %s" % list(rows[0].keys()))
    check(len(rows) == s["particles"], "particles.csv: %d rows for %d particles" %
          (len(rows), s["particles"]))
    frames = sorted(f for f in os.listdir(out) if f.startswith("frame_"))
    v = meshio.read(os.path.join(out, frames[-1]))
    check(len(v.points) == s["particles"], "last frame: %d points" % len(v.points))
    # the frame (deformed positions) lies inside the form's bounds, a displacement aside
    u = v.point_data["displacement"]
    ref = v.points - u
    l0 = s["l0"]
    check(ref.min(axis=0).min() > bounds["form.stl"][0].min() - l0 and
          ref.max(axis=0).max() < bounds["form.stl"][1].max() + l0,
          "last frame and form.stl do not overlay")
    paraview(out, s, bounds["form.stl"], frames[-1])
    return bounds["form.obj"]


def preview(domain, tmp):
    """hmps voxelize's preview: what each support and load selects, and l0 for a count."""
    p = subprocess.run([HMPS, "voxelize", domain, "--out", os.path.join(tmp, "vox")],
                       capture_output=True, text=True)
    check(p.returncode == 0, "voxelize: exit %d" % p.returncode)
    # the small domain: 16 x 8 x 8 particles, the wall one layer of 8 x 8, the edge load 8
    check("support wall (/supports/0): 64 particles, fixed x y z" in p.stdout,
          "voxelize preview lacks the support's count: %s" % p.stdout)
    check("load /load_cases/0/loads/0: 8 particles, (0, 0, -1.25e+05) N each" in p.stdout,
          "voxelize preview lacks the load's count and force: %s" % p.stdout)
    check("formfind estimate: about" in p.stdout, "voxelize preview lacks the estimate")
    p = subprocess.run([HMPS, "voxelize", domain, "--out", os.path.join(tmp, "vox2"),
                        "--particles", "50000"], capture_output=True, text=True)
    m = re.search(r"gives (\d+) particles", p.stdout)
    check(m is not None and abs(int(m.group(1)) / 50000 - 1) < 0.1,
          "voxelize --particles 50000: %s" % p.stdout[:300])


def main():
    tmp = tempfile.mkdtemp(prefix="hmps-exports-")
    dom = json.load(open(os.path.join(DATA, "small_domain.json")))
    dom["units"] = "m"

    # the same domain in millimetres: every box corner, l0 and the filter radius × 1000
    def scale(x):
        if isinstance(x, dict):
            return {k: [1000 * c for c in v] if k in ("min", "max") else scale(v)
                    for k, v in x.items()}
        if isinstance(x, list):
            return [scale(v) for v in x]
        return x
    mm = scale(dom)
    mm["units"] = "mm"
    mm["l0"] = dom["l0"] * 1000
    if "filter_radius" in dom.get("form_finding", {}):
        mm["form_finding"]["filter_radius"] = dom["form_finding"]["filter_radius"] * 1000
    for name, d in (("m", dom), ("mm", mm)):
        json.dump(d, open(os.path.join(tmp, name + ".json"), "w"))
        run(os.path.join(tmp, name + ".json"), os.path.join(tmp, name))
    preview(os.path.join(tmp, "m.json"), tmp)
    if problems:
        print("\n".join(problems), file=sys.stderr)
        sys.exit(1)
    bm = examine(os.path.join(tmp, "m"), 1.0)
    bmm = examine(os.path.join(tmp, "mm"), 1000.0)
    drawn = browse(os.path.join(tmp, "mm"))
    diff = screenshot_matches(os.path.join(tmp, "mm"), os.path.join(DATA, "report_screenshot.png"),
                              tmp)
    check(abs(bmm[0] - 1000 * bm[0]).max() < 1e-3 and abs(bmm[1] - 1000 * bm[1]).max() < 1e-3,
          "the mm run's form.obj is not 1000 x the m run's")
    if problems:
        print("\n".join(problems), file=sys.stderr)
        sys.exit(1)
    print("exports: STL, OBJ, PLY, GLB, CSV and VTU read back by meshio and ParaView in m and mm; "
          "report.html drew %s "
          "pixels in headless Chromium, its screenshot %s from the stored one; all checks pass" %
          (drawn, "%.3f" % diff if diff is not None else "not compared"))


if __name__ == "__main__":
    main()
