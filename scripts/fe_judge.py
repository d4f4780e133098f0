#!/usr/bin/env python3
"""Continuum-FE judge of a form: every particle of a form's re-analysis JSON (form_<case>.json,
written by hmps formfind) becomes one cubic 8-node hexahedron of edge l0 (CalculiX C3D8I, or
C3D20R with --c3d20r), and the compliance f . u of the same problem is computed by CalculiX
(Debian package calculix-ccx).

Two placements of supports and loads:
  particles  hmps's own: the nodes of every supported particle's voxel are fixed in the
             supported components; each loaded particle's force is split equally over its
             voxel's nodes (the model-error judge: the same problem as the particle model).
  faces      the stated problem (needs --domain, box regions): a support or load region that is
             at most l0 thick along an axis and touches the bounding-box face there acts on that
             face only: its particles' voxel nodes on the face are fixed, or share the load's
             total force equally (the clamp on the nodes of a cantilever's x = 0 face and the
             line load on the nodes of its edge x = max, z = min: the SIMP benchmark's
             definition). A load with a "face" ("+x" ... "-z", analysis cases) acts as a
             uniform traction on the loaded voxels' faces on that side, by the consistent
             nodal loads of the element faces; a constraint with a "face" fixes the nodes of the
             selected voxels' faces on that side. An analysis case (with "constraints" and
             "loads") is judged by its own regions; a design domain's form needs --domain,
             and its load case's "self_weight" adds rho g l0^3 per voxel along -z (a uniform
             body force, by its consistent nodal loads), as hmps bench quality's judge does.
--refine N meshes every voxel with N x N x N elements (particles placement only; each loaded
particle's force is then a uniform body force over its voxel, by its consistent nodal loads):
the check of whether one element per voxel is converged on a form's thin members.
--full-box also solves the whole bounding box of the form (every lattice site solid) with the
same placement and prints C / C_thinning = C n_box / (C_box n_form) (equal-mass uniform thinning:
E scaled by the volume ratio; linear, so C_thinning = C_box n_box / n_form).
Usage: fe_judge.py FORM.json [--placement particles|faces --domain DOMAIN.json] [--full-box]
                   [--c3d20r] [--refine N]
Prints one JSON object.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

AXES = {"x": 0, "y": 1, "z": 2}


def particles_of(doc):
    """Lattice centres of the case's boxes (the form JSON lists one box per particle column)."""
    l0 = doc["lattice"]["l0"]
    pts = set()
    for b in doc["lattice"]["boxes"]:
        lo = [round(v / l0) for v in b["min"]]
        hi = [round(v / l0) for v in b["max"]]
        off = [v for v in b["min"] + b["max"] if abs(v / l0 - round(v / l0)) > 1e-9]
        if off:  # hmps weights such particles (solver::fill_boxes_weighted); one voxel each here
            print(f"fe_judge: box faces {off} are not on voxel faces (k l0): the FE rounds them "
                  "to the nearest, so it is not hmps's weighted lattice", file=sys.stderr)
        for i in range(lo[0], hi[0]):
            for j in range(lo[1], hi[1]):
                for k in range(lo[2], hi[2]):
                    pts.add((i, j, k))
    return l0, pts


def inside(p, l0, box):
    c = [(p[a] + 0.5) * l0 for a in range(3)]
    return all(box["min"][a] < c[a] < box["max"][a] for a in range(3))


def write_step(f, fixed, forces, static="*STATIC"):
    """The deck's loaded-node set and its static step: fixed {node: dofs}, forces {node: [f]}."""
    f.write("*NSET, NSET=NLOAD\n" + "\n".join(str(n) for n in sorted(forces)) + "\n")
    f.write(f"*STEP\n{static}\n*BOUNDARY\n")
    for n, dofs in sorted(fixed.items()):
        for d in sorted(dofs):
            f.write(f"{n}, {d}, {d}, 0.\n")
    f.write("*CLOAD\n")
    for n, fv in sorted(forces.items()):
        for a in range(3):
            if fv[a] != 0:
                f.write(f"{n}, {a + 1}, {fv[a]:.12e}\n")
    f.write("*NODE PRINT, NSET=NLOAD\nU\n*END STEP\n")


def run_ccx(tmp, forces, who):
    """Runs CalculiX on tmp/form.inp and returns the compliance f . u over the loaded nodes."""
    run = subprocess.run(["ccx", "-i", "form"], cwd=tmp, capture_output=True, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS=os.environ.get(
                             "OMP_NUM_THREADS", "2")))
    dat = os.path.join(tmp, "form.dat")
    if run.returncode != 0 or not os.path.exists(dat):
        sys.exit(f"{who}: ccx failed:\n" + run.stdout[-2000:] + run.stderr[-2000:])
    u = {}
    with open(dat) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 4:
                try:
                    u[int(parts[0])] = [float(v) for v in parts[1:]]
                except ValueError:
                    pass
    if set(u) != set(forces):
        sys.exit(f"{who}: ccx printed displacements of %d of %d loaded nodes" %
                 (len(set(u) & set(forces)), len(forces)))
    return sum(forces[n][a] * u[n][a] for n in forces for a in range(3))


def solve(l0, pts, doc, placement, etype, regions=None, refine=1):
    lo = [min(p[a] for p in pts) for a in range(3)]
    hi = [max(p[a] for p in pts) + 1 for a in range(3)]
    nid = {}

    def node(key):
        if key not in nid:
            nid[key] = len(nid) + 1
        return nid[key]

    corners = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2)]
    edges = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
             (0, 4), (1, 5), (2, 6), (3, 7)]
    s = 2 * refine  # node indices in units of l0 / s (edge midpoints of sub-elements included)
    elems, voxel_nodes, voxel_loads = [], {}, {}
    subs = [(a, b, c) for a in range(refine) for b in range(refine) for c in range(refine)]
    for p in sorted(pts):
        nodes, share = [], {}
        for sub in subs:  # refine³ elements per voxel (one by default)
            base = tuple(s * p[t] + 2 * sub[t] for t in range(3))
            cn = [tuple(base[t] + c[t] for t in range(3)) for c in corners]
            conn = [node(q) for q in cn]
            mids = [tuple((cn[a][t] + cn[b][t]) // 2 for t in range(3)) for a, b in edges]
            if etype == "C3D20R":
                conn += [node(q) for q in mids]
            elems.append(conn)
            nodes += cn + (mids if etype == "C3D20R" else [])
            # a uniform body force's consistent nodal shares of this element (trilinear: 1/8 per
            # corner; serendipity: -1/8 per corner, 1/6 per edge midpoint), per unit voxel force
            for q in cn:
                share[q] = share.get(q, 0.0) + (1 / 8 if etype == "C3D8I" else -1 / 8) / len(subs)
            if etype == "C3D20R":
                for q in mids:
                    share[q] = share.get(q, 0.0) + (1 / 6) / len(subs)
        # the voxel's nodes (corners, and for C3D20R the edge midpoints)
        voxel_nodes[p] = list(dict.fromkeys(nodes))
        voxel_loads[p] = share

    def on_faces(key, box):
        """Whether node `key` lies on every bounding-box face that the region is thin against."""
        for a in range(3):
            if box["max"][a] - box["min"][a] > 1.01 * l0:
                continue
            for side, bound in ((0, lo[a]), (1, hi[a])):
                face = bound * l0
                touches = (box["min"][a] <= face + 1e-9 * l0) if side == 0 else \
                    (box["max"][a] >= face - 1e-9 * l0)
                if touches and key[a] != s * bound:
                    return False
        return True

    fixed = {}  # node -> set of dofs
    supports, loads, self_weight = (regions if regions else
                                    (doc["constraints"], doc["loads"], False))
    for c in supports:
        box = c["region"]["box"]
        dofs = {AXES[f] + 1 for f in c["fix"]}
        held = c.get("face")  # an analysis case's face constraint: that face's nodes
        for p in pts:
            if not inside(p, l0, box):
                continue
            for key in voxel_nodes[p]:
                if held:
                    a_ax = AXES[held[1]]
                    if key[a_ax] != s * p[a_ax] + (s if held[0] == "+" else 0):
                        continue
                elif placement == "faces" and not on_faces(key, box):
                    continue
                fixed.setdefault(nid[key], set()).update(dofs)
    forces = {}  # node -> [fx, fy, fz]
    for ld in loads:
        box = ld["region"]["box"]
        sel = [p for p in pts if inside(p, l0, box)]
        if placement == "particles" and refine == 1:
            per = [f / len(sel) for f in ld["force"]]
            for p in sel:
                ns = [nid[k] for k in voxel_nodes[p]]
                for n in ns:
                    acc = forces.setdefault(n, [0.0, 0.0, 0.0])
                    for a in range(3):
                        acc[a] += per[a] / len(ns)
        elif placement == "particles":
            # refined: each particle's force as a uniform body force over its voxel (its consistent
        # nodal loads; at refine 1 the C3D8I shares are the same, 1/8 per corner)
            per = [f / len(sel) for f in ld["force"]]
            for p in sel:
                for k, w in voxel_loads[p].items():
                    acc = forces.setdefault(nid[k], [0.0, 0.0, 0.0])
                    for a in range(3):
                        acc[a] += w * per[a]
        elif "face" in ld:
            # a load on a named face (an analysis case's "face": "+x"): a uniform traction on
            # the loaded voxels' faces on that side, each face's share at its nodes by the
            # consistent load of the element face (bilinear: a quarter per corner; serendipity:
            # -1/12 per corner, 1/3 per edge midpoint)
            a_ax, side = AXES[ld["face"][1]], ld["face"][0]
            share = [f / len(sel) for f in ld["force"]]
            for p in sel:
                plane = 2 * p[a_ax] + (2 if side == "+" else 0)
                fn = [k for k in voxel_nodes[p] if k[a_ax] == plane]
                for k in fn:
                    corner = all((k[t] - 2 * p[t]) % 2 == 0 for t in range(3))
                    wgt = (0.25 if etype == "C3D8I" else (-1 / 12 if corner else 1 / 3))
                    acc = forces.setdefault(nid[k], [0.0, 0.0, 0.0])
                    for t in range(3):
                        acc[t] += wgt * share[t]
        else:
            ns = sorted({nid[k] for p in sel for k in voxel_nodes[p] if on_faces(k, box)})
            for n in ns:
                acc = forces.setdefault(n, [0.0, 0.0, 0.0])
                for a in range(3):
                    acc[a] += ld["force"][a] / len(ns)
    m = doc["material"]
    if self_weight:
        # the load case's self-weight (the domain's "self_weight"): rho g l0^3 per voxel along -z,
        # a uniform body force over the voxel by its consistent nodal loads
        weight = m["density"] * 9.81 * l0 ** 3
        for p in pts:
            for k, w in voxel_loads[p].items():
                forces.setdefault(nid[k], [0.0, 0.0, 0.0])[2] -= w * weight
    with tempfile.TemporaryDirectory() as tmp:
        inp = os.path.join(tmp, "form.inp")
        with open(inp, "w") as f:
            f.write("*NODE, NSET=NALL\n")
            for key, n in nid.items():
                f.write(f"{n}, {key[0] * l0 / s:.12e}, {key[1] * l0 / s:.12e}, "
                        f"{key[2] * l0 / s:.12e}\n")
            f.write(f"*ELEMENT, TYPE={etype}, ELSET=EALL\n")
            for e, conn in enumerate(elems, 1):
                if len(conn) > 15:
                    f.write(f"{e}, " + ", ".join(map(str, conn[:15])) + ",\n" +
                            ", ".join(map(str, conn[15:])) + "\n")
                else:
                    f.write(f"{e}, " + ", ".join(map(str, conn)) + "\n")
            f.write("*MATERIAL, NAME=M\n*ELASTIC\n"
                    f"{m['E']:.12e}, {m['poisson']}\n*SOLID SECTION, ELSET=EALL, MATERIAL=M\n")
            write_step(f, fixed, forces)
        compliance = run_ccx(tmp, forces, "fe_judge")
    return {"compliance": compliance, "elements": len(elems), "nodes": len(nid),
            "fixed_nodes": len(fixed), "loaded_nodes": len(forces)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("form")
    ap.add_argument("--placement", choices=["particles", "faces"], default="faces")
    ap.add_argument("--full-box", action="store_true")
    ap.add_argument("--c3d20r", action="store_true")
    ap.add_argument("--refine", type=int, default=1,
                    help="elements per voxel edge (refine³ per voxel; a mesh-convergence check)")
    ap.add_argument("--domain", help="design-domain JSON (faces: its support and load regions)")
    ap.add_argument("--case", help="its load case (default: the first)")
    a = ap.parse_args()
    if a.refine < 1:
        sys.exit("fe_judge: --refine must be at least 1")
    if a.refine > 1 and a.placement != "particles":
        # a line load or a clamp's edge is singular in the continuum: refining such a faces
        # problem measures that singularity, not the form
        sys.exit("fe_judge: --refine takes --placement particles (each particle's force as a "
                 "body force over its voxel, its supported voxels' nodes fixed)")
    doc = json.load(open(a.form))
    regions = None
    if a.placement == "faces" and not a.domain and "constraints" not in doc:
        sys.exit("fe_judge: --placement faces needs --domain (or an analysis case of its own)")
    if a.placement == "faces" and a.domain:
        dom = json.load(open(a.domain))
        sc = 1e-3 if dom.get("units", "m") == "mm" else 1.0

        def box_of(r, path):
            if "box" not in r:
                sys.exit(f"fe_judge: {path}: only box regions are supported")
            return {"box": {k: [v * sc for v in r["box"][k]] for k in ("min", "max")}}
        sup = [{"region": box_of(s["region"], f"/supports/{i}"), "fix": s["fix"]}
               for i, s in enumerate(dom["supports"])]
        cases = dom["load_cases"]
        lc = next((c for c in cases if c["name"] == a.case), None) if a.case else cases[0]
        if lc is None:
            sys.exit(f"fe_judge: no load case {a.case}")
        lds = [{"region": box_of(l["region"], "/load_cases/loads"), "force": l["force"]}
               for l in lc["loads"]]
        regions = (sup, lds, bool(lc.get("self_weight", False)))
    l0, pts = particles_of(doc)
    etype = "C3D20R" if a.c3d20r else "C3D8I"
    out = {"form": a.form, "placement": a.placement, "element": etype, "l0": l0,
           "particles": len(pts)}
    out["refine"] = a.refine
    out.update(solve(l0, pts, doc, a.placement, etype, regions, a.refine))
    if a.full_box:
        lo = [min(p[t] for p in pts) for t in range(3)]
        hi = [max(p[t] for p in pts) for t in range(3)]
        box = {(i, j, k) for i in range(lo[0], hi[0] + 1) for j in range(lo[1], hi[1] + 1)
               for k in range(lo[2], hi[2] + 1)}
        full = solve(l0, box, doc, a.placement, etype, regions, a.refine)
        out["box_particles"] = len(box)
        out["box_compliance"] = full["compliance"]
        out["compliance_over_box"] = out["compliance"] / full["compliance"]
        out["compliance_over_thinning"] = out["compliance"] * len(pts) / (full["compliance"] *
                                                                         len(box))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
