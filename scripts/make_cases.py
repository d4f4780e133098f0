#!/usr/bin/env python3
"""Writes the thesis's verification cases into cases/ (run from the repository root).

The JSON files are committed; this script documents how they were made and regenerates them."""
import json
import math
import os

STEEL = {"E": 210e9, "poisson": 0.3, "density": 7850}
OUT = "cases"


def box(lo, hi):
    return {"box": {"min": lo, "max": hi}}


def write(name, doc):
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


def fmt(v):
    return ("%g" % v)


# table 1: axial bar 0.04 x 0.01 x 0.01, one layer with x fixed, pin, P = 5000 N at the far end
for strategy, l0 in [(s, l) for s in ["relaxation", "load_increment"] for l in [0.002, 0.001]]:
    # pin at the section centre when a particle sits there, else at the nearest one below it;
    # the second particle shares its z so that the free Poisson contraction stays symmetric
    n = round(0.01 / l0)
    c = 0.005 if n % 2 else 0.005 - l0 / 2
    name = "axial_%s_l0_%s" % (strategy, fmt(l0))
    write(name, {
        "name": name,
        "description": "Thesis table 1: bar 0.04 x 0.01 x 0.01 m (40 layers at l0 = 0.001); "
                       "the first layer (centre x = -l0/2) has x fixed, one particle y,z and one "
                       "z (a statically determinate pin); P = 5000 N on the last layer. L = "
                       "0.04 - l0 between the first and last layer.",
        "material": STEEL,
        "lattice": {"l0": l0, "stabilisation": 0, "boxes": [{"min": [-l0, 0, 0], "max": [0.04 - l0, 0.01, 0.01]}]},
        "constraints": [
            {"region": box([-l0, 0, 0], [0, 0.01, 0.01]), "fix": ["x"]},
            {"region": {"point": [-l0 / 2, c, c]}, "fix": ["y", "z"]},
            {"region": {"point": [-l0 / 2, c + l0, c]}, "fix": ["z"]},
        ],
        "loads": [{"region": box([0.04 - 2 * l0, 0, 0], [0.04 - l0, 0.01, 0.01]),
                   "force": [5000, 0, 0]}],
        "solver": {"strategy": strategy},
        "output": {"probes": [
            {"name": "V", "quantity": "displacement", "component": "x",
             "region": box([0.04 - 2 * l0, 0, 0], [0.04 - l0, 0.01, 0.01])},
            {"name": "sigma_x", "quantity": "stress", "component": "xx",
             "region": box([0.019, 0, 0], [0.019 + l0, 0.01, 0.01])},
        ]},
    })

# table 2: pure shear of a 0.02 m cube, 4 clamped layers behind x = 0
for strategy, l0 in [(s, l) for s in ["relaxation", "load_increment"] for l in [0.002, 0.001]]:
    a = 0.02
    name = "shear_%s_l0_%s" % (strategy, fmt(l0))
    write(name, {
        "name": name,
        "description": "Thesis table 2 in a pure-shear configuration: cube 0.02 m, 4 clamped "
                       "layers behind x = 0; the tractions of a uniform shear stress tau = P/A "
                       "= 5 MPa: P = 2000 N in +y on the end layer x = L, +P in x on the top "
                       "layer y = a and -P in x on the bottom layer y = 0. Exact solution u_y = "
                       "tau x / G; V = tau L / G at the end layer.",
        "material": STEEL,
        "lattice": {"l0": l0, "stabilisation": 0, "boxes": [{"min": [-4 * l0, 0, 0], "max": [a, a, a]}]},
        "constraints": [{"region": box([-4 * l0, 0, 0], [0, a, a]), "fix": ["x", "y", "z"]}],
        "loads": [
            {"region": box([a - l0, 0, 0], [a, a, a]), "force": [0, 2000, 0]},
            {"region": box([0, a - l0, 0], [a, a, a]), "force": [2000, 0, 0]},
            {"region": box([0, 0, 0], [a, l0, a]), "force": [-2000, 0, 0]},
        ],
        "solver": {"strategy": strategy},
        "output": {"probes": [
            {"name": "V", "quantity": "displacement", "component": "y",
             "region": box([a - l0, 0, 0], [a, a, a])},
            {"name": "tau", "quantity": "stress", "component": "xy",
             "region": box([0.006, 0.006, 0], [0.014, 0.014, a])},
        ]},
    })

# table 3: cantilevers, section 0.02 x 0.02, 4 clamped layers behind x = 0, tip load 0.005 N
for L in [0.04, 0.08, 0.16]:
    for l0 in [0.004, 0.002, 0.001]:
        name = "cantilever_L%s_l0_%s" % (fmt(L), fmt(l0))
        write(name, {
            "name": name,
            "description": "Thesis table 3: cantilever 0.02 x 0.02 m, L = %s m from the last "
                           "clamped layer to the loaded layer, l0 = %s m, 4 clamped layers, "
                           "tip load 0.005 N in -z spread over the last layer." % (fmt(L), fmt(l0)),
            "material": STEEL,
            "lattice": {"l0": l0, "stabilisation": 0, "boxes": [{"min": [-4 * l0, 0, 0], "max": [L, 0.02, 0.02]}]},
            "constraints": [{"region": box([-4 * l0, 0, 0], [0, 0.02, 0.02]),
                             "fix": ["x", "y", "z"]}],
            "loads": [{"region": box([L - l0, 0, 0], [L, 0.02, 0.02]), "force": [0, 0, -0.005]}],
            "solver": {"strategy": "relaxation"},
            "output": {"history_interval": 50, "probes": [
                {"name": "tip_w", "quantity": "displacement", "component": "z",
                 "region": box([L - l0, 0, 0], [L, 0.02, 0.02])},
            ]},
        })

# issue 6: Euler columns 0.02 x 0.02 x 0.4 m along x, 1 kN compression over the top layer
# (default stabilised model). Clamped-free: 4 clamped layers behind x = 0. Pinned-pinned: one
# particle of the bottom layer fixed, its neighbour in y fixed in z (no torsion), and the same
# particle of the top layer in y and z (a whole layer fixed in x would clamp the rotation). The
# particle is the centre one for an odd count across (l0 = 0.004) and l0/2 off the axis for an
# even count; each region holds exactly one particle (a 2 x 2 patch would restrain rotation:
# +17 % at l0 = 0.002 before this was fixed).
for kind in ["clamped_free", "pinned_pinned"]:
    for l0 in [0.004, 0.002, 0.001]:
        name = "column_%s_l0_%s" % (kind, fmt(l0))
        L, a, c = 0.4, 0.02, 0.01
        lo = -4 * l0 if kind == "clamped_free" else 0

        cc = (math.floor(round(a / l0) / 2) + 0.5) * l0  # a particle centre at or next to c

        def centre(x0, x1, dy=0.0):
            return box([x0, cc + dy - l0 / 4, cc - l0 / 4], [x1, cc + dy + l0 / 4, cc + l0 / 4])

        if kind == "clamped_free":
            cons = [{"region": box([lo, 0, 0], [0, a, a]), "fix": ["x", "y", "z"]}]
        else:
            cons = [{"region": centre(0, l0), "fix": ["x", "y", "z"]},
                    {"region": centre(0, l0, l0), "fix": ["z"]},
                    {"region": centre(L - l0, L), "fix": ["y", "z"]}]
        write(name, {
            "name": name,
            "description": "Euler column %s, 0.02 x 0.02 x 0.4 m steel along x, l0 = %s m, 1 kN "
                           "compression spread over the top layer." % (kind.replace("_", "-"), fmt(l0)),
            "material": STEEL,
            "lattice": {"l0": l0, "boxes": [{"min": [lo, 0, 0], "max": [L, a, a]}]},
            "constraints": cons,
            "loads": [{"region": box([L - l0, 0, 0], [L, a, a]), "force": [-1000, 0, 0]}],
            "solver": {"strategy": "newton"},
            "output": {"probes": [{"name": "top_u", "quantity": "displacement", "component": "x",
                                   "region": box([L - l0, 0, 0], [L, a, a])}]},
        })

# issue 6 / thesis figure 5: beams 0.02 x 0.02 m of span L along x, a central load in -z spread
# over the top particles within l0 of mid-span. Fixed-fixed: 4 clamped layers behind each end,
# 210 kN. Simply supported: the bottom edge line at x = 0 pinned (x, y, z), the one at x = L a
# roller (z), 420 kN. Default stabilised model, Newton.
for kind, P in [("fixed_fixed", 210e3), ("simply_supported", 420e3)]:
    for L in [0.16, 0.32]:
        for l0 in [0.004, 0.002]:
            name = "beam_%s_L%s_l0_%s" % (kind, fmt(L), fmt(l0))
            a = 0.02
            if kind == "fixed_fixed":
                lo, hi = -4 * l0, L + 4 * l0
                cons = [{"region": box([lo, 0, 0], [0, a, a]), "fix": ["x", "y", "z"]},
                        {"region": box([L, 0, 0], [hi, a, a]), "fix": ["x", "y", "z"]}]
            else:
                lo, hi = 0, L
                cons = [{"region": box([0, 0, 0], [l0, a, l0]), "fix": ["x", "y", "z"]},
                        {"region": box([L - l0, 0, 0], [L, a, l0]), "fix": ["z"]}]
            mid = box([L / 2 - l0, 0, 0], [L / 2 + l0, a, a])
            write(name, {
                "name": name,
                "description": "Thesis figure 5: %s beam 0.02 x 0.02 m, span L = %s m, l0 = %s m, "
                               "central load %g kN in -z over the top particles within l0 of "
                               "mid-span." % (kind.replace("_", "-"), fmt(L), fmt(l0), P / 1e3),
                "material": STEEL,
                "lattice": {"l0": l0, "boxes": [{"min": [lo, 0, 0], "max": [hi, a, a]}]},
                "constraints": cons,
                "loads": [{"region": box([L / 2 - l0, 0, a - l0], [L / 2 + l0, a, a]),
                           "force": [0, 0, -P]}],
                "solver": {"strategy": "newton"},
                "output": {"probes": [{"name": "mid_w", "quantity": "displacement",
                                       "component": "z", "region": mid}]},
            })

# issue 6: sway buckling of a portal frame (in the x-z plane): clamped columns of height
# H = 0.402 m (base to the beam's centre line) and a beam of span B = 0.4 m between column centre
# lines, members 0.02 m in the frame's plane and 0.06 m deep out of it (so that the in-plane sway
# mode comes first), 1 kN on top of each column. Theory: theory::portal_sway_kh.
for l0 in [0.004, 0.002]:
    name = "portal_frame_l0_%s" % fmt(l0)
    a, d, H, B = 0.02, 0.06, 0.402, 0.4
    zc = H - a / 2
    write(name, {
        "name": name,
        "description": "Portal frame: clamped columns 0.02 x 0.06 m, H = 0.402 m to the beam's "
                       "centre line, beam span 0.4 m between column centre lines, 1 kN on top of "
                       "each column, l0 = %s m; sway buckling in the x-z plane." % fmt(l0),
        "material": STEEL,
        "lattice": {"l0": l0, "boxes": [{"min": [0, 0, -4 * l0], "max": [a, d, zc]},
                                        {"min": [B, 0, -4 * l0], "max": [B + a, d, zc]},
                                        {"min": [0, 0, zc], "max": [B + a, d, H + a / 2]}]},
        "constraints": [{"region": box([0, 0, -4 * l0], [a, d, 0]), "fix": ["x", "y", "z"]},
                        {"region": box([B, 0, -4 * l0], [B + a, d, 0]), "fix": ["x", "y", "z"]}],
        "loads": [{"region": box([0, 0, H + a / 2 - l0], [a, d, H + a / 2]), "force": [0, 0, -1000]},
                  {"region": box([B, 0, H + a / 2 - l0], [B + a, d, H + a / 2]),
                   "force": [0, 0, -1000]}],
        "solver": {"strategy": "newton"},
        "output": {"probes": [{"name": "top_sway", "quantity": "displacement", "component": "x",
                               "region": box([0, 0, zc], [B + a, d, H + a / 2])}]},
    })
