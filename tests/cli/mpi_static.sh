#!/usr/bin/env bash
# The distributed static solve (the HMPS_MPI build): the same case serially and under mpirun on
# 1, 2 and 4 ranks (oversubscribed on small machines) gives the same compliance and tip
# deflection to the solver's tolerance (with the Schwarz multigrid preconditioner on 1 and 2 ranks,
# block Jacobi on 4), summary.json names the ranks, only rank 0 writes, and an
# MPI run of a strategy it does not distribute is refused naming the JSON path.
# Usage: mpi_static.sh HMPS MPIEXEC DATA_DIR
set -euo pipefail
hmps=$1 mpiexec=$2 data=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
case_file=$data/mpi_cantilever.json
launch=("$mpiexec" --oversubscribe)
[ "$(id -u)" -eq 0 ] && launch+=(--allow-run-as-root)

"$hmps" analyze "$case_file" --out "$work/serial" > /dev/null 2>&1
for n in 1 2 4; do
  "${launch[@]}" -np $n "$hmps" analyze "$case_file" --out "$work/ranks$n" > "$work/ranks$n.log" 2>&1 ||
    { echo "mpi_static: $n ranks failed:"; cat "$work/ranks$n.log"; exit 1; }
done
python3 - "$work" "$(dirname "$0")" <<'PY'
import json, sys, pathlib
work = pathlib.Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
from checks import Checks  # tests/cli/checks.py
serial = json.loads((work / "serial" / "summary.json").read_text())
check = Checks()
check("serial run converged", serial["stop"] == "converged")
for n in (1, 2, 4):
    s = json.loads((work / f"ranks{n}" / "summary.json").read_text())
    check(f"{n} ranks converged", s["stop"] == "converged")
    check(f"{n} ranks: summary.json names {s.get('ranks', 1)} ranks", s.get("ranks", 1) == n)
    dc = abs(s["compliance_J"] / serial["compliance_J"] - 1)
    dw = abs(s["probes"]["tip_w"] / serial["probes"]["tip_w"] - 1)
    # Newton stops at |r| / |f| < 1e-9; the same equilibrium to round-off is far below 1e-8
    check(f"{n} ranks: compliance {s['compliance_J']:.12g} J, serial "
          f"{serial['compliance_J']:.12g} J (relative difference {dc:.1e})", dc < 1e-8)
    check(f"{n} ranks: tip_w {s['probes']['tip_w']:.12g} m (relative difference {dw:.1e})",
          dw < 1e-8)
    written = sorted(p.name for p in (work / f"ranks{n}").iterdir())
    check(f"{n} ranks: the serial run's files, once ({', '.join(written)})",
          written == sorted(p.name for p in (work / "serial").iterdir()))
# the preconditioner each run reports: multigrid on 1 and 2 ranks, block Jacobi on 4
for n, kind in ((1, "additive Schwarz multigrid"), (2, "additive Schwarz multigrid"),
                (4, "block Jacobi")):
    log = (work / f"ranks{n}.log").read_text()
    check(f"{n} ranks: preconditioner {kind}", kind in log)
check.done()
PY
# refused WHAT CODE PATTERN OUT CMD…: CMD exits with CODE ("nonzero": any but 0), its output names
# PATTERN, and the output folder OUT was not made
refused() {
  local what=$1 want=$2 pattern=$3 out=$4 code
  shift 4
  set +e
  "$@" > "$out.log" 2>&1
  code=$?
  set -e
  if { [ "$want" = nonzero ] && [ $code -eq 0 ]; } || { [ "$want" != nonzero ] && [ $code -ne "$want" ]; } ||
     ! grep -q "$pattern" "$out.log" || [ -e "$out" ]; then
    echo "FAIL $what: exit $code, output:"; cat "$out.log"
    exit 1
  fi
  echo "ok   $what is refused (exit $code)"
}
# a dynamic strategy is not distributed: refused before any output, naming the JSON path
sed 's/"strategy": "newton"/"strategy": "relaxation"/' "$case_file" > "$work/relaxation.json"
refused "an MPI run of the relaxation strategy" nonzero "/solver/strategy" "$work/refused" \
  "${launch[@]}" -np 2 "$hmps" analyze "$work/relaxation.json" --out "$work/refused"
# commands that are not distributed refuse to run once per rank
refused "hmps voxelize on 2 ranks" 2 "only .hmps analyze. and .hmps formfind. are distributed" \
  "$work/vox" "${launch[@]}" -np 2 "$hmps" voxelize "$data/small_domain.json" --out "$work/vox"
