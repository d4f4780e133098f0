"""Shared by the Python checks in tests/cli: a counter of checks that prints each result (also the
MPI scripts' inline checks), and the clamped bar whose compliance is known exactly
(fe_judge_check.py, fe_surface_check.py)."""
import sys


class Checks:
    """check(what, ok[, detail]) prints "ok" or "FAIL" with what (and detail); done() exits 1 if
    any check failed."""

    def __init__(self):
        self.fails = 0

    def __call__(self, what, ok, detail=""):
        print(("ok   " if ok else "FAIL ") + what + (": " + detail if detail else ""))
        self.fails += not ok

    def done(self):
        sys.exit(1 if self.fails else 0)


def bar_case(n, l0, E, F):
    """An analysis case of n voxels in a row (Poisson's ratio 0), the first voxel fixed, a total
    force F along the bar on the last; and its exact compliance F^2 (n - 2 + 1/3) l0 / (E A): the
    fixed voxel rigid, the n - 2 between carrying F, the last stretched by a uniform body force."""
    case = {"material": {"E": E, "poisson": 0.0, "density": 7850},
            "lattice": {"l0": l0, "boxes": [{"min": [0, 0, 0], "max": [n * l0, l0, l0]}]},
            "constraints": [{"region": {"box": {"min": [0, 0, 0], "max": [l0, l0, l0]}},
                             "fix": ["x", "y", "z"]}],
            "loads": [{"region": {"box": {"min": [(n - 1) * l0, 0, 0], "max": [n * l0, l0, l0]}},
                       "force": [F, 0, 0]}]}
    return case, F * F * (n - 2 + 1 / 3) * l0 / (E * l0 * l0)
