"""The Python module against the command line and its own contract (docs/python.md).

Run by ctest (`python_module`) with PYTHONPATH=<build>/python, HMPS_CLI=<build>/app/hmps and
HMPS_TEST_DATA=tests/data; or by hand: PYTHONPATH=build/python HMPS_CLI=build/app/hmps
HMPS_TEST_DATA=tests/data python3 -m pytest tests/python
"""

import csv
import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hmps

CLI = os.environ.get("HMPS_CLI", "build/app/hmps")
DATA = Path(os.environ.get("HMPS_TEST_DATA", Path(__file__).parent.parent / "data"))
CASES = Path(os.environ.get("HMPS_CASES", Path(__file__).parent.parent.parent / "cases"))
DOMAIN = DATA / "small_domain.json"  # 16 x 8 x 8 cantilever domain, volume fraction 0.5
CASE = DATA / "small_cantilever.json"


def cli(*args, check=True):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"hmps {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def domain_dict():
    return json.loads(DOMAIN.read_text())


# ---------------------------------------------------------------- inputs


def test_domain_from_a_dict_is_the_domain_from_its_file():
    a = hmps.load_domain(DOMAIN)
    b = hmps.load_domain(domain_dict())
    assert a.document == b.document
    assert (a.name, a.units, a.l0, a.load_cases) == (b.name, b.units, b.l0, b.load_cases)
    assert a.l0 == pytest.approx(0.125)


@pytest.mark.parametrize(
    "edit, path",
    [
        (lambda d: d.update(l0=-1), "/l0"),
        (lambda d: d.update(colour="red"), "/colour"),
        (lambda d: d["material"].update(poisson=0.7), "/material/poisson"),
        (lambda d: d["bodies"][0]["box"].update(max=[2, 1]), "/bodies/0/box/max"),
        (lambda d: d.update(bodies=[]), "/bodies"),
        (lambda d: d["form_finding"].update(target_volume_fraction=2), "/form_finding"),
    ],
)
def test_bad_input_raises_input_error_with_the_json_path(edit, path):
    d = domain_dict()
    edit(d)
    with pytest.raises(hmps.InputError) as e:
        dom = hmps.load_domain(d)
        hmps.formfind(dom)  # the form-finding settings are read by the run
    assert isinstance(e.value, ValueError)
    assert e.value.path.startswith(path), (e.value.path, str(e.value))
    assert path in str(e.value)


def test_not_json_is_an_input_error():
    d = domain_dict()
    d["l0"] = float("nan")
    with pytest.raises(hmps.InputError):
        hmps.load_domain(d)
    with pytest.raises(hmps.InputError) as e:
        hmps.load_domain(DATA / "malformed.json")
    assert "malformed JSON" in str(e.value)
    with pytest.raises(hmps.InputError):
        hmps.load_domain(DATA / "no_such_file.json")


def test_voxelize_matches_the_command_line(tmp_path):
    p = hmps.voxelize(DOMAIN)
    assert p.x.shape == (1024, 3) and p.ijk.shape == (1024, 3)
    assert np.allclose(p.x, (p.ijk + 0.5) * p.l0)
    assert p.l0 == pytest.approx(0.125) and p.units == "m"
    assert p.load_cases == ["edge"] and len(p.loads) == 1
    # the stated 1 MN downwards, spread over the loaded particles
    assert p.loads[0].sum(axis=0) == pytest.approx([0, 0, -1e6])
    assert (p.fixed == 7).sum() == 64  # the clamped layer, 8 x 8
    cli("voxelize", DOMAIN, "--out", tmp_path / "v")
    summary = json.loads((tmp_path / "v" / "summary.json").read_text())
    assert summary["particles"] == len(p)


def test_mesh_of_a_block_is_closed_and_keeps_its_volume():
    ijk = np.stack(np.meshgrid(range(6), range(5), range(4), indexing="ij"), -1).reshape(-1, 3)
    x = (ijk + 0.5) * 2.0  # mm
    for smooth in (True, False):
        s = hmps.mesh(x, 2.0, units="mm", smooth=smooth)
        assert s.ok, s.checks
        assert s.checks["closed"] and s.checks["manifold"] and not s.checks["self_intersecting"]
        assert s.checks["length_unit"] == "mm"
        assert s.faces.shape[1] == 3 and s.faces.max() < len(s.vertices)
        assert s.volume == pytest.approx(len(x) * 8.0, rel=0.05)
    with pytest.raises(hmps.InputError):
        hmps.mesh(x, -1)
    with pytest.raises(ValueError):
        hmps.mesh(x[:, :2], 2.0)


# ---------------------------------------------------------------- analysis


def test_analyze_gives_the_command_lines_numbers(tmp_path):
    r = hmps.analyze(CASE)
    assert r.converged
    cli("analyze", CASE, "--out", tmp_path / "a")
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    # bit-identical: the summary's numbers are written with round-trip precision
    assert r.steps == summary["steps"]
    for name, value in r.probes.items():
        assert value == summary["probes"][name]
    n = r.particles
    assert r.positions.shape == (n, 3) and r.displacement.shape == (n, 3)
    assert r.stress.shape == (n, 3, 3) and r.det_F.shape == (n,) and r.von_mises.shape == (n,)
    assert np.allclose(r.stress, np.transpose(r.stress, (0, 2, 1)), rtol=1e-9, atol=1e-6)
    assert np.all(np.abs(r.det_F - 1) < 1e-3)
    # compliance: the load's work, positive, and its tip deflection the probe's
    assert r.compliance > 0 and r.compliance == summary["compliance_J"]
    assert r.history["step"][-1] == r.steps and len(r.history["residual"]) > 2
    assert r.history["tip_w"][-1] == pytest.approx(r.probes["tip_w"])


def test_analyze_progress_can_stop_the_run():
    seen = []

    def progress(step):
        seen.append(step.step)
        return step.step < 300

    r = hmps.analyze(CASE, progress=progress)
    assert r.stop == "step_limit" and "aborted" in r.message
    assert seen[-1] == 300 and r.steps == 300


def test_analyze_from_a_dict_with_an_error_in_it():
    d = json.loads(CASE.read_text())
    d["solver"]["strategy"] = "magic"
    with pytest.raises(hmps.InputError) as e:
        hmps.analyze(d)
    assert e.value.path == "/solver/strategy"


def test_buckle_a_column():
    d = json.loads(CASE.read_text())
    d["loads"][0]["force"] = [-1, 0, 0]  # axial compression of the cantilever
    b = hmps.buckle(d, modes=2)
    assert b.ok, b.message
    assert len(b.load_factors) == 2 and 0 < b.load_factors[0] <= b.load_factors[1]
    assert b.modes.shape == (2, len(b.positions), 3)
    assert np.abs(b.modes[0]).max() == pytest.approx(1)
    assert b.indicator.shape == (len(b.positions),)


# ---------------------------------------------------------------- form finding


def test_formfind_is_the_command_line_run_bit_for_bit(tmp_path):
    r = hmps.formfind(hmps.load_domain(domain_dict(), base_dir=DATA), out=tmp_path / "py")
    cli("formfind", DOMAIN, "--out", tmp_path / "cli", "--quiet")
    py, ref = tmp_path / "py", tmp_path / "cli"
    for name in ("form.stl", "form.obj", "form.ply", "particles.csv", "form_edge.json"):
        assert (py / name).read_bytes() == (ref / name).read_bytes(), name

    # history.csv: every column but the wall times
    def history(folder):
        rows = list(csv.reader(open(folder / "history.csv")))
        keep = [k for k, name in enumerate(rows[0]) if not name.endswith("_s")]
        return [[row[k] for k in keep] for row in rows]

    assert history(py) == history(ref)
    s = json.loads((ref / "summary.json").read_text())
    assert r.status == s["status"] and r.iterations == s["iterations"]
    assert r.objective["form"] == s["objective"]["form"]
    assert r.objective["uniform_thinning"] == s["objective"]["uniform_thinning"]
    assert r.history["objective"][-1] == s["objective"]["form"]
    assert len(r.particles) == s["particles"] == r.solid.sum()
    # the particles are those of particles.csv (written to 10 digits)
    rows = list(csv.reader(open(ref / "particles.csv")))
    xyz = np.array([[float(v) for v in row[:3]] for row in rows[1:]])
    assert len(xyz) == len(r.particles)
    assert np.allclose(np.sort(xyz, axis=0), np.sort(r.particles, axis=0), atol=1e-9)
    assert r.surface.ok and len(r.surface.faces) == s["mesh"]["triangles"]
    assert r.summary["objective"]["form"] == s["objective"]["form"]


def test_formfind_without_output_folder_gives_the_same_form():
    a = hmps.formfind(DOMAIN)
    b = hmps.formfind(domain_dict())
    assert a.finished and a.status == b.status
    assert np.array_equal(a.solid, b.solid)
    assert np.array_equal(a.history["objective"], b.history["objective"])
    assert a.surface is not None and a.surface.ok and a.summary is None
    assert a.surface.volume == pytest.approx(len(a.particles) * a.l0**3, rel=0.01)
    assert a.objective["form"] < a.objective["uniform_thinning"]


def test_progress_sees_every_iteration_and_stop_ends_the_run_cleanly(tmp_path):
    seen = []
    r = hmps.formfind(DOMAIN, out=tmp_path / "run", progress=seen.append,
                      stop=lambda: len(seen) >= 4)
    assert r.status == "interrupted" and r.iterations == 4
    assert [it.iteration for it in seen] == [0, 1, 2, 3]
    # the solid particles after each iteration's update: what the next one analyses
    assert [len(it.positions) for it in seen[:-1]] == [it.particles for it in seen[1:]]
    assert np.array_equal(seen[-1].positions, r.particles)
    assert len(r.particles) == r.solid.sum()
    assert (tmp_path / "run" / "checkpoint.bin").exists()
    # resumed, it ends where the uninterrupted run ends
    done = hmps.formfind(DOMAIN, out=tmp_path / "run", resume=True)
    whole = hmps.formfind(DOMAIN)
    assert done.status == whole.status
    assert np.array_equal(done.history["objective"], whole.history["objective"])
    assert np.array_equal(done.solid, whole.solid)


def test_an_error_in_a_callback_is_raised_after_the_run_stops(tmp_path):
    def progress(it):
        if it.iteration == 2:
            raise RuntimeError("drawing failed")

    with pytest.raises(RuntimeError, match="drawing failed"):
        hmps.formfind(DOMAIN, out=tmp_path / "run", progress=progress)
    assert (tmp_path / "run" / "checkpoint.bin").exists()


def test_ctrl_c_interrupts_and_leaves_the_checkpoint(tmp_path):
    def progress(it):
        if it.iteration == 1:
            os.kill(os.getpid(), signal.SIGINT)  # as a notebook's interrupt button does

    with pytest.raises(KeyboardInterrupt):
        hmps.formfind(DOMAIN, out=tmp_path / "run", progress=progress)
    assert (tmp_path / "run" / "checkpoint.bin").exists()
    r = hmps.formfind(DOMAIN, out=tmp_path / "run", resume=True)
    assert r.finished


def test_the_gil_is_released_during_a_run():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.01)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    r = hmps.formfind(DOMAIN)
    end = time.perf_counter()
    done.set()
    t.join()
    assert r.finished
    during = [x for x in ticks if start < x < end]
    # a thread blocked by the GIL would tick about once per iteration at most
    assert len(during) > 0.5 * (end - start) / 0.01 * 0.5, (len(during), end - start)


def test_a_run_that_cannot_start_raises_input_error():
    d = domain_dict()
    d["supports"][0]["fix"] = ["z"]
    with pytest.raises(hmps.InputError) as e:
        hmps.formfind(d)
    assert e.value.path == "/supports"
