"""Shared by the verification scripts (verify_suite.py, stated_suite.py, placement_study.py):
write an analysis case, solve it with `hmps analyze`, and judge it by CalculiX
(scripts/fe_judge.py)."""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def write_case(doc, out, stem):
    """Writes the case JSON as OUT/STEM.json and returns the path."""
    file = os.path.join(out, stem + ".json")
    with open(file, "w") as f:
        json.dump(doc, f, indent=1)
    return file


def analyze(hmps, file, out_dir):
    """`hmps analyze FILE --out OUT_DIR`: (summary.json as a dict, None), or (None, the last line
    of its message) when it refuses or fails."""
    r = subprocess.run([hmps, "analyze", file, "--out", out_dir], capture_output=True, text=True)
    if r.returncode != 0:
        lines = (r.stderr.strip() or r.stdout.strip()).splitlines()
        return None, lines[-1] if lines else f"exit {r.returncode}"
    with open(os.path.join(out_dir, "summary.json")) as f:
        return json.load(f), None


def fe_compliance(file, placement, c3d20r=False):
    """The FE compliance of the case by fe_judge.py with this placement: (C [J], None), or
    (None, the end of its message)."""
    cmd = [sys.executable, os.path.join(HERE, "fe_judge.py"), file, "--placement", placement]
    if c3d20r:
        cmd.append("--c3d20r")
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip()[-300:]
    return json.loads(r.stdout)["compliance"], None
