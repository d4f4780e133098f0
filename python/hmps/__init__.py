"""hmps: particle-based structural form finding for architects (docs/python.md).

The same libraries, validation and results as the ``hmps`` command line::

    import hmps
    domain = hmps.load_domain({...})          # a dict, or a path to a domain JSON
    result = hmps.formfind(domain, progress=lambda it: print(it.iteration, it.objective))
    result.surface.write_obj("form.obj")

Bad input raises ``hmps.InputError`` (a ``ValueError``) whose ``.path`` is the JSON path.
Solves release the GIL; Ctrl-C (also in a notebook) stops a run after its current iteration
or step and raises ``KeyboardInterrupt`` (a form finding with ``out`` leaves its checkpoint:
continue with ``resume=True``).
"""

from __future__ import annotations

import json
import os
from types import SimpleNamespace
from typing import Any, Callable, Mapping, Optional, Union

from . import _hmps
from ._hmps import AnalysisCase, Domain, InputError, __version__
from .results import AnalysisResult, BucklingResult, FormFindResult, Particles, Surface

__all__ = [
    "AnalysisCase", "AnalysisResult", "BucklingResult", "Domain", "FormFindResult", "InputError",
    "Particles", "Surface", "analyze", "buckle", "formfind", "load_case", "load_domain", "mesh",
    "voxelize", "__version__",
]

PathLike = Union[str, os.PathLike]


def _json_text(document: Mapping[str, Any]) -> str:
    # NaN and infinity are not JSON: refuse them as the files' parser does
    try:
        return json.dumps(document, allow_nan=False)
    except ValueError as e:
        raise InputError(f"/: not valid JSON ({e})") from None
    except TypeError as e:
        raise InputError(f"/: not representable as JSON ({e})") from None


def _stand_in(document: Mapping[str, Any], base_dir: Optional[PathLike]) -> str:
    # the file a dict stands for: its name (or "domain") in base_dir (default: the working
    # folder), where its relative STL paths resolve
    name = document.get("name") if isinstance(document.get("name"), str) else None
    folder = os.path.abspath(os.fspath(base_dir) if base_dir is not None else os.getcwd())
    return os.path.join(folder, (name or "domain") + ".json")


def _load(source, kind, parse, load_file, base_dir):
    # a parsed object as it is, a dict through the files' parser, else a path
    if isinstance(source, kind):
        return source
    if isinstance(source, Mapping):
        return parse(_json_text(source), _stand_in(source, base_dir))
    return load_file(os.fspath(source))


def load_domain(source: Union[PathLike, Mapping[str, Any], Domain],
                base_dir: Optional[PathLike] = None) -> Domain:
    """A validated design domain from a JSON file or a dict of the same content
    (docs/design-domain.md). Raises InputError with the JSON path on bad input."""
    return _load(source, Domain, _hmps.parse_domain, _hmps.load_domain_file, base_dir)


def load_case(source: Union[PathLike, Mapping[str, Any], AnalysisCase],
              base_dir: Optional[PathLike] = None) -> AnalysisCase:
    """A validated analysis case from a JSON file or a dict (docs/analysis-format.md)."""
    return _load(source, AnalysisCase, _hmps.parse_case, _hmps.load_case_file, base_dir)


def voxelize(domain: Union[PathLike, Mapping[str, Any], Domain],
             max_particles: Optional[float] = None) -> Particles:
    """The particles of a domain (``hmps voxelize``)."""
    r = _hmps.voxelize(load_domain(domain), float(max_particles or 0))
    return Particles(**r)


def mesh(particles: Any, l0: float, units: str = "m", smooth: bool = True, refinement: int = 3,
         smoothing_steps: int = 16, max_offset: float = 0.4, adaptivity: float = 0.0,
         remesh: float = 0.0) -> Surface:
    """The checked surface of particles (cubes of side ``l0`` at the (n, 3) centres, both in
    ``units``), as ``hmps mesh`` makes form.stl: smooth (faired within ``max_offset`` l0 of the
    cube union, its volume kept) or the staircase cube union (``smooth=False``)."""
    r = _hmps.surface(particles, float(l0), units, bool(smooth), int(smoothing_steps),
                      float(max_offset), int(refinement), float(adaptivity), float(remesh))
    return Surface(units=units, **r)


def analyze(case: Union[PathLike, Mapping[str, Any], AnalysisCase],
            threads: Optional[int] = None,
            progress: Optional[Callable[[SimpleNamespace], Any]] = None,
            out: Optional[PathLike] = None,
            max_particles: Optional[float] = None) -> AnalysisResult:
    """Runs an analysis case (``hmps analyze``). ``progress(step)`` is called at every history
    row with the step's measures (step, time, load_scale, residual, kinetic_ratio, ...);
    returning False stops the run. With ``out`` the files of ``hmps analyze`` are written."""
    cb = None if progress is None else (lambda d: progress(SimpleNamespace(**d)))
    r = _hmps.analyze(load_case(case), int(threads or 0), float(max_particles or 0), cb,
                      os.fspath(out) if out is not None else "")
    return AnalysisResult(**r)


def buckle(case: Union[PathLike, Mapping[str, Any], AnalysisCase], modes: int = 3,
           threads: Optional[int] = None,
           progress: Optional[Callable[[int, int, int], Any]] = None,
           max_particles: Optional[float] = None) -> BucklingResult:
    """Linearised buckling of an analysis case (``hmps buckle``); ``progress(done, total, cg)``
    after each Lanczos step."""
    r = _hmps.buckle(load_case(case), int(modes), int(threads or 0), float(max_particles or 0),
                     progress)
    return BucklingResult(**r)


def formfind(domain: Union[PathLike, Mapping[str, Any], Domain],
             out: Optional[PathLike] = None, resume: bool = False,
             progress: Optional[Callable[[SimpleNamespace], Any]] = None,
             stop: Optional[Callable[[], bool]] = None,
             threads: Optional[int] = None, verbose: bool = False, whole: bool = False,
             max_particles: Optional[float] = None) -> FormFindResult:
    """Form finding of a domain (``hmps formfind``).

    ``progress(it)`` is called after every iteration with its record (iteration, objective,
    compliance, volume_fraction, particles, removed, added, cg, seconds, ...) and
    ``it.positions``, the (n, 3) solid particle centres in the domain's units (to draw live);
    returning False, or ``stop()`` returning True, ends the run cleanly after that iteration
    (status "interrupted"; with ``out`` its checkpoint stays for ``resume=True``). With ``out``
    the run writes everything ``hmps formfind`` writes (form.stl, report.html, summary.json, ...)
    and the result's surface and summary are those files'; without it nothing is written.
    """
    def callback(record: dict, positions: Any) -> bool:
        go_on = True
        if progress is not None:
            go_on = progress(SimpleNamespace(positions=positions, **record)) is not False
        if stop is not None and stop():
            go_on = False
        return go_on

    d = load_domain(domain)
    want = progress is not None or stop is not None
    r = _hmps.formfind(d, os.fspath(out) if out is not None else "", bool(resume),
                       int(threads or 0), bool(whole), False, float(max_particles or 0),
                       bool(verbose), callback if want else None)
    surface = r.pop("surface")
    if surface is not None:
        surface = Surface(units=r["units"], **surface)
    return FormFindResult(surface=surface, **r)
