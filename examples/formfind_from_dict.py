"""A form found from a domain written as a Python dict, drawn live and written as OBJ.

Notebook-style: run it cell by cell in Jupyter, or as a script
    PYTHONPATH=build/python python3 examples/formfind_from_dict.py [OUT_DIR]
It writes OUT_DIR/form.obj, OUT_DIR/history.png and OUT_DIR/form.png (default
results/python_demo); the drawing needs matplotlib (Debian: python3-matplotlib).
"""

import sys
from pathlib import Path

import hmps

out = Path(sys.argv[1] if len(sys.argv) > 1 else "results/python_demo")
out.mkdir(parents=True, exist_ok=True)

# %% the demo domain: a 2 x 1 x 1 m steel cantilever, clamped at x = 0, 1 MN on the free
# end's bottom edge, half of the material kept (cases/domains/cantilever_2x1x1_demo.json)
l0 = 0.0625
domain = {
    "name": "python_demo",
    "units": "m",
    "l0": l0,
    "material": {"E": 210e9, "poisson": 0.3, "density": 7850},
    "bodies": [{"name": "domain", "box": {"min": [0, 0, 0], "max": [2, 1, 1]}}],
    "supports": [{"name": "wall", "region": {"box": {"min": [0, 0, 0], "max": [l0, 1, 1]}},
                  "fix": ["x", "y", "z"]}],
    "load_cases": [{"name": "edge", "loads": [
        {"region": {"box": {"min": [2 - l0, 0, 0], "max": [2, 1, l0]}},
         "force": [0, 0, -1e6]}]}],
    "form_finding": {"target_volume_fraction": 0.5, "filter_radius": 3 * l0,
                     "max_iterations": 150},
}

# %% form finding with a live line per iteration (in a notebook: redraw a plot here)
def progress(it):
    print(f"iteration {it.iteration:3d}  objective {it.objective:9.4f} J  "
          f"volume {it.volume_fraction:.3f}  particles {it.particles}", end="\r")

result = hmps.formfind(domain, progress=progress)
print()
print(f"{result.status} after {result.iterations} iterations in {result.wall_s:.1f} s; "
      f"C / C_uniform-thinning {result.objective['form'] / result.objective['uniform_thinning']:.3f}")

# %% the surface: checked, closed, in the domain's units
surface = result.surface
print(f"surface: {len(surface.vertices)} vertices, {len(surface.faces)} triangles, "
      f"closed {surface.checks['closed']}, volume {surface.volume:.4f} m^3")
surface.write_obj(out / "form.obj")

# %% drawing (optional)
try:
    import matplotlib

    matplotlib.use("Agg" if __name__ == "__main__" else matplotlib.get_backend())
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no pictures (apt-get install python3-matplotlib)")
else:
    h = result.history
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(h["iteration"], h["objective"], label="compliance [J]")
    ax2 = ax.twinx()
    ax2.plot(h["iteration"], h["volume_fraction"], "C1", label="volume fraction")
    ax.set_xlabel("iteration")
    ax.set_ylabel("compliance [J]")
    ax2.set_ylabel("volume fraction")
    fig.tight_layout()
    fig.savefig(out / "history.png", dpi=100)

    fig = plt.figure(figsize=(7, 4.5))
    ax = fig.add_subplot(projection="3d")
    v, f = surface.vertices, surface.faces
    ax.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=f, color="0.75", edgecolor="none",
                    shade=True)
    ax.set_box_aspect(tuple(v.max(axis=0) - v.min(axis=0)))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    fig.tight_layout()
    fig.savefig(out / "form.png", dpi=100)
    print(f"pictures: {out / 'history.png'}, {out / 'form.png'}")
print(f"written: {out / 'form.obj'}")
