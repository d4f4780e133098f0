"""A form's surface as the (vertices, faces) pair COMPAS takes, without importing COMPAS.

    PYTHONPATH=build/python python3 examples/compas_mesh.py [OUT.json]

``compas.datastructures.Mesh.from_vertices_and_faces(vertices, faces)`` takes a list of
[x, y, z] and a list of vertex-index lists; this script builds them from a form found on
tests/data/small_domain.json, checks them as COMPAS would need them (every face a triangle of
existing vertices, each edge shared by two faces in opposite directions: closed and
consistently oriented), writes them as JSON, and builds the COMPAS mesh if COMPAS is there.
"""

import json
import sys
from collections import Counter
from pathlib import Path

import hmps

here = Path(__file__).resolve().parent
result = hmps.formfind(here.parent / "tests" / "data" / "small_domain.json")
vertices, faces = result.surface.vertices_and_faces()

# the checks a half-edge mesh needs
assert all(len(f) == 3 and all(0 <= i < len(vertices) for i in f) for f in faces)
edges = Counter((f[k], f[(k + 1) % 3]) for f in faces for k in range(3))
assert all(n == 1 and edges[(b, a)] == 1 for (a, b), n in edges.items()), "not a closed 2-manifold"
print(f"{result.name}: {len(vertices)} vertices, {len(faces)} faces, "
      f"{len(edges) // 2} edges, Euler characteristic {len(vertices) - len(edges) // 2 + len(faces)}")

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("results/compas_mesh.json")
out.parent.mkdir(parents=True, exist_ok=True)
out.write_text(json.dumps({"vertices": vertices, "faces": faces}))
print(f"written: {out}")

try:
    from compas.datastructures import Mesh
except ImportError:
    print("COMPAS is not installed; Mesh.from_vertices_and_faces(vertices, faces) takes the pair")
else:
    mesh = Mesh.from_vertices_and_faces(vertices, faces)
    print(f"COMPAS mesh: {mesh.number_of_vertices()} vertices, {mesh.number_of_faces()} faces")
