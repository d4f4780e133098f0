#!/usr/bin/env python3
"""Writes cases/domains/l_bracket.stl: a closed, outward-oriented binary STL in millimetres of an
L-bracket profile (in the x-z plane: a wall flange 60 mm thick and 200 mm high, an arm 200 mm
long and 60 mm deep) extruded 80 mm in y, as an architect's own part; used by
cases/domains/l_bracket.json (whose bolt holes are void cylinders). Run from the repository
root."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stl_binary  # noqa: E402

WIDTH = 80.0  # y extent [mm]
# the profile, counter-clockwise seen from -y (x right, z up)
PROFILE = [(0, 0), (60, 0), (60, 140), (200, 140), (200, 200), (0, 200)]
# the profile's triangles (indices into PROFILE), counter-clockwise in the x-z plane
CAPS = [(0, 1, 2), (0, 2, 5), (2, 3, 4), (2, 4, 5)]

tris = []
front = [(x, 0.0, z) for x, z in PROFILE]  # y = 0, outward normal -y
back = [(x, WIDTH, z) for x, z in PROFILE]  # y = WIDTH, outward normal +y
for a, b, c in CAPS:
    # counter-clockwise in (x, z) seen from -y is clockwise seen from +y: the front face keeps
    # the order (normal (x × z) = -y), the back face reverses it
    tris.append((front[a], front[b], front[c]))
    tris.append((back[a], back[c], back[b]))
n = len(PROFILE)
for k in range(n):
    a, b = k, (k + 1) % n
    # the side wall of edge a -> b: outward is to the right of a -> b in (x, z)
    tris.append((front[a], back[a], back[b]))
    tris.append((front[a], back[b], front[b]))


# outward check: the divergence theorem gives the profile's area times the width
volume = sum(a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]) for a, b, c in tris) / 6
assert abs(volume - (60 * 200 + 140 * 60) * WIDTH) < 1e-6, volume

stl_binary.write("cases/domains/l_bracket.stl", tris, "hmps l_bracket, units mm")
