#!/usr/bin/env bash
# Form finding on MPI ranks (the HMPS_MPI build): every rank runs the loop, the inner solves are
# distributed. The same domain serially (the whole form, as an MPI run solves it) and on 2 ranks
# gives the same form: the same iterations and final particles, objectives equal to the inner
# tolerance; rank 0 writes the outputs, once.
# Usage: mpi_formfind.sh HMPS MPIEXEC DATA_DIR
set -euo pipefail
hmps=$1 mpiexec=$2 data=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
launch=("$mpiexec" --oversubscribe)
[ "$(id -u)" -eq 0 ] && launch+=(--allow-run-as-root)

"$hmps" formfind "$data/small_domain.json" --whole --quiet --out "$work/serial" > /dev/null 2>&1
"${launch[@]}" -np 2 "$hmps" formfind "$data/small_domain.json" --quiet --out "$work/ranks2" \
  > "$work/ranks2.log" 2>&1 || { echo "mpi_formfind: 2 ranks failed:"; cat "$work/ranks2.log"; exit 1; }
python3 - "$work" <<'PY'
import csv, json, sys, pathlib
work = pathlib.Path(sys.argv[1])
failures = 0
def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    failures += not ok
a = json.loads((work / "serial" / "summary.json").read_text())
b = json.loads((work / "ranks2" / "summary.json").read_text())
check(a["status"] == b["status"], f"status {a['status']} / {b['status']}")
check(b.get("ranks") == 2 and "ranks" not in a, f"summary.json: ranks {b.get('ranks')}")
check(a["iterations"] == b["iterations"], f"iterations {a['iterations']} / {b['iterations']}")
check(a["particles"] == b["particles"], f"particles {a['particles']} / {b['particles']}")
for key in ("form", "full_domain", "uniform_thinning"):
    x, y = a["objective"][key], b["objective"][key]
    d = abs(y / x - 1)
    check(d < 1e-4, f"objective {key} {x:.10g} / {y:.10g} J (relative {d:.1e})")
def form(run):
    with open(work / run / "particles.csv") as f:
        return sorted((r["x_m"], r["y_m"], r["z_m"]) for r in csv.DictReader(f))
check(form("serial") == form("ranks2"), "the same final particles")
check(sorted(p.name for p in (work / "serial").iterdir()) ==
      sorted(p.name for p in (work / "ranks2").iterdir()), "the same files")
sys.exit(1 if failures else 0)
PY
