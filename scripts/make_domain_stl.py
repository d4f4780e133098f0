#!/usr/bin/env python3
"""Writes cases/domains/arch.stl: a closed, outward-oriented binary STL of an arch (a half
annulus in the x-z plane, inner radius 0.6 m, outer 0.8 m, extruded 0.3 m in y), used by
cases/domains/arch_stl.json. Run from the repository root."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stl_binary  # noqa: E402

R_IN, R_OUT, WIDTH, N = 0.6, 0.8, 0.3, 48
CX = 0.8  # the arch spans x in [0, 1.6]


def ring(r, y):
    return [(CX + r * math.cos(math.pi * (1 - k / N)), y, r * math.sin(math.pi * (1 - k / N)))
            for k in range(N + 1)]


oi, oo = ring(R_IN, 0.0), ring(R_OUT, 0.0)      # front face y = 0
bi, bo = ring(R_IN, WIDTH), ring(R_OUT, WIDTH)  # back face y = WIDTH
tris = []


def quad(a, b, c, d):  # counter-clockwise seen from outside
    tris.append((a, b, c))
    tris.append((a, c, d))


for k in range(N):
    quad(oo[k], oo[k + 1], bo[k + 1], bo[k])   # outer surface
    quad(oi[k], bi[k], bi[k + 1], oi[k + 1])   # inner surface (faces the opening)
    quad(oi[k], oi[k + 1], oo[k + 1], oo[k])   # front y = 0
    quad(bi[k], bo[k], bo[k + 1], bi[k + 1])   # back y = WIDTH
quad(oi[0], oo[0], bo[0], bi[0])               # left foot z = 0
quad(oi[N], bi[N], bo[N], oo[N])               # right foot z = 0


stl_binary.write("cases/domains/arch.stl", tris, "hmps arch")
