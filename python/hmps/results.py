"""Result types of the hmps Python module: plain dataclasses of NumPy arrays."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np


@dataclass
class Particles:
    """The particles of a voxelised domain (``hmps.voxelize``).

    ``x`` are the centres, shape (n, 3), in the domain's units; ``ijk`` the lattice indices;
    ``role`` 0 design / 1 non-design; ``fixed`` the support bits (1 x, 2 y, 4 z); ``loads`` one
    (n, 3) array of forces [N] per load case (self-weight included).
    """

    x: np.ndarray
    ijk: np.ndarray
    role: np.ndarray
    fixed: np.ndarray
    loads: List[np.ndarray]
    load_cases: List[str]
    l0: float
    units: str
    stats: Dict[str, Any]

    def __len__(self) -> int:
        return len(self.x)


@dataclass
class Surface:
    """A closed triangle surface: ``vertices`` (m, 3) in ``units``, ``faces`` (k, 3) vertex
    indices, counter-clockwise seen from outside; ``checks`` are those of form.stl (closed,
    manifold, outward, self-intersection, volume and offsets); ``ok`` whether all pass."""

    vertices: np.ndarray
    faces: np.ndarray
    ok: bool
    checks: Dict[str, Any]
    units: str = "m"

    def write_obj(self, path: str | os.PathLike) -> None:
        """Writes the surface as a Wavefront OBJ (vertices in ``units``)."""
        with open(path, "w", encoding="ascii") as f:
            f.write(f"# hmps surface, units {self.units}\n")
            for v in self.vertices:
                f.write(f"v {v[0]:.9g} {v[1]:.9g} {v[2]:.9g}\n")
            for t in self.faces:
                f.write(f"f {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")

    def vertices_and_faces(self) -> tuple[list[list[float]], list[list[int]]]:
        """Plain lists, as ``compas.datastructures.Mesh.from_vertices_and_faces`` takes them."""
        return self.vertices.tolist(), self.faces.tolist()

    @property
    def volume(self) -> float:
        """Enclosed volume [units³] from the divergence theorem."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@dataclass
class AnalysisResult:
    """An analysis (``hmps.analyze``), SI units: positions and displacements [m] (n, 3), von
    Mises [Pa] (n,), Cauchy stress [Pa] (n, 3, 3), det F (n,), compliance f·u [J], the probes
    of the case, and the history as a dict of arrays (the columns of history.csv)."""

    name: str
    stop: str
    message: str
    steps: int
    particles: int
    l0: float
    positions: np.ndarray
    displacement: np.ndarray
    von_mises: np.ndarray
    stress: np.ndarray
    det_F: np.ndarray
    compliance: float
    probes: Dict[str, float]
    history: Dict[str, np.ndarray]
    wall_s: float
    threads: int
    cg_iterations: int

    @property
    def converged(self) -> bool:
        return self.stop == "converged"


@dataclass
class BucklingResult:
    """Linearised buckling (``hmps.buckle``): load factors λ_k (critical load = λ_k × the case's
    load), modes (k, n, 3) with max |φ| = 1, the buckling indicator (n,) of mode 1, the
    particle positions [m] and the pre-buckling displacement [m]."""

    ok: bool
    message: str
    compressed: bool
    compression_ratio: float
    load_factors: np.ndarray
    reference_load_N: float
    critical_loads_N: np.ndarray
    modes: np.ndarray
    indicator: np.ndarray
    positions: np.ndarray
    prebuckling: np.ndarray
    cg_iterations: int


@dataclass
class FormFindResult:
    """A form finding (``hmps.formfind``): the final particles (n, 3) in the domain's units,
    the solid mask over the candidate ``sites``, the history (a dict of arrays, one row per
    iteration; ``compliance`` is iterations × load cases, in J), the objectives [J], the surface
    (or None when the run did not finish), the buckling load factor of the final form (None when
    the domain's buckling pass is off), and with ``out`` the summary.json written."""

    name: str
    status: str
    message: str
    iterations: int
    wall_s: float
    units: str
    history: Dict[str, np.ndarray]
    load_cases: List[str]
    particles: np.ndarray
    solid: np.ndarray
    objective: Dict[str, float]
    buckling_load_factor: Optional[float]
    mirrored: bool
    solved_particles: int
    linear: bool
    surface: Optional[Surface] = None
    summary: Optional[Dict[str, Any]] = None
    report_ok: Optional[bool] = None
    report_message: str = ""
    sites: Optional[np.ndarray] = None
    l0: Optional[float] = None
    extra: Dict[str, Any] = field(default_factory=dict)

    @property
    def finished(self) -> bool:
        """Whether the loop ended with a form (converged, stationary or max_iterations)."""
        return self.status in ("converged", "stationary", "max_iterations")

    @property
    def volume_fraction(self) -> float:
        return float(self.history["volume_fraction"][-1]) if self.iterations else float("nan")
