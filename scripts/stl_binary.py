"""Writes triangles as a binary STL with facet normals (scripts/make_domain_stl.py and
scripts/make_bracket_stl.py)."""
import math
import struct


def normal(a, b, c):
    """Unit normal of the triangle a, b, c (counter-clockwise seen from its front)."""
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    s = math.sqrt(sum(x * x for x in n)) or 1.0
    return [x / s for x in n]


def write(path, tris, title):
    """tris: triangles of three (x, y, z) points; title: the 80-byte header's text."""
    with open(path, "wb") as f:
        f.write(title.encode("ascii").ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", *normal(*t)))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(struct.pack("<H", 0))
