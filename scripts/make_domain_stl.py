#!/usr/bin/env python3
"""Writes cases/domains/arch.stl: a closed, outward-oriented binary STL of an arch (a half
annulus in the x-z plane, inner radius 0.6 m, outer 0.8 m, extruded 0.3 m in y), used by
cases/domains/arch_stl.json. Run from the repository root."""
import math
import struct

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


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    s = math.sqrt(sum(x * x for x in n)) or 1.0
    return [x / s for x in n]


with open("cases/domains/arch.stl", "wb") as f:
    f.write(b"hmps arch".ljust(80, b" "))
    f.write(struct.pack("<I", len(tris)))
    for t in tris:
        f.write(struct.pack("<3f", *normal(*t)))
        for p in t:
            f.write(struct.pack("<3f", *p))
        f.write(struct.pack("<H", 0))
