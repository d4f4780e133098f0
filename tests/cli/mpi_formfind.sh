#!/usr/bin/env bash
# Form finding on MPI ranks (the HMPS_MPI build): every rank runs the loop, the inner solves are
# distributed. The same domain serially (the whole form, as an MPI run solves it) and on 2 ranks
# gives the same form: the same iterations and final particles, objectives equal to the inner
# tolerance, and so does the serial run of the symmetric part; rank 0 writes the outputs, once.
# Usage: mpi_formfind.sh HMPS MPIEXEC DATA_DIR
set -euo pipefail
hmps=$1 mpiexec=$2 data=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
launch=("$mpiexec" --oversubscribe)
[ "$(id -u)" -eq 0 ] && launch+=(--allow-run-as-root)

"$hmps" formfind "$data/small_domain.json" --whole --quiet --out "$work/serial" > /dev/null 2>&1
# as a serial run solves it by default: the symmetric part only, another preconditioner
"$hmps" formfind "$data/small_domain.json" --quiet --out "$work/mirrored" > /dev/null 2>&1
"${launch[@]}" -np 2 "$hmps" formfind "$data/small_domain.json" --quiet --out "$work/ranks2" \
  > "$work/ranks2.log" 2>&1 || { echo "mpi_formfind: 2 ranks failed:"; cat "$work/ranks2.log"; exit 1; }
python3 - "$work" "$(dirname "$0")" <<'PY'
import csv, json, sys, pathlib
work = pathlib.Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
from checks import Checks  # tests/cli/checks.py
check = Checks()
a = json.loads((work / "serial" / "summary.json").read_text())
b = json.loads((work / "ranks2" / "summary.json").read_text())
check(f"status {a['status']} / {b['status']}", a["status"] == b["status"])
check(f"summary.json: ranks {b.get('ranks')}", b.get("ranks") == 2 and "ranks" not in a)
check(f"iterations {a['iterations']} / {b['iterations']}", a["iterations"] == b["iterations"])
check(f"particles {a['particles']} / {b['particles']}", a["particles"] == b["particles"])
for key in ("form", "full_domain", "uniform_thinning"):
    x, y = a["objective"][key], b["objective"][key]
    d = abs(y / x - 1)
    check(f"objective {key} {x:.10g} / {y:.10g} J (relative {d:.1e})", d < 1e-4)
def form(run):
    with open(work / run / "particles.csv") as f:
        return sorted((r["x_m"], r["y_m"], r["z_m"]) for r in csv.DictReader(f))
check("the same final particles", form("serial") == form("ranks2"))
# the update check (form_finding.decision_tolerance) makes the form independent of how the
# inner solves were done
check("the same final particles as the serial run of the symmetric part",
      form("mirrored") == form("ranks2"))
check("the same files", sorted(p.name for p in (work / "serial").iterdir()) ==
      sorted(p.name for p in (work / "ranks2").iterdir()))
check.done()
PY
