#!/usr/bin/env bash
# Kill a form-finding run with SIGKILL at many points and resume it: the result must be the
# uninterrupted run's. The points are the N-th atomic file write of the run, just before its
# rename (a half-written temporary file is left) or just after (HMPS_FAULT, io/output.hpp): in
# every phase, from the first checkpoint through frames, history and checkpoints of each
# iteration to the final report. Usage: resume_kill.sh HMPS DATA_DIR
set -u
hmps=$1 data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$data/small_domain.json" "$tmp/domain.json"
# (in a subshell, whose stderr takes the shell's own "Killed" line)
run() { ( "$hmps" formfind "$@" --quiet --threads 2 >/dev/null 2>>"$tmp/log"; exit $? ) 2>/dev/null; }
run "$tmp/domain.json" --out "$tmp/ref"
ref_code=$?
# the same outputs as the reference, timings aside
same() {
  python3 - "$tmp/ref" "$1" <<'PY'
import csv, json, os, sys
ref, out = sys.argv[1], sys.argv[2]
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items()
                if not (k.endswith("_s") or k in ("seconds", "wall", "domain", "file"))}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
def rows(d):
    with open(os.path.join(d, "history.csv")) as f:
        return [{k: v for k, v in r.items() if not k.endswith("_s")} for r in csv.DictReader(f)]
problems = []
if strip(json.load(open(os.path.join(ref, "summary.json")))) != \
        strip(json.load(open(os.path.join(out, "summary.json")))):
    problems.append("summary.json differs")
if rows(ref) != rows(out):
    problems.append("history.csv differs")
for f in sorted(os.listdir(ref)):
    if f.endswith(".stl") or f.endswith(".vtu") or f == "form.pvd":
        if not os.path.exists(os.path.join(out, f)):
            problems.append(f + " missing")
        elif open(os.path.join(ref, f), "rb").read() != open(os.path.join(out, f), "rb").read():
            problems.append(f + " differs")
left = [f for f in os.listdir(out) if ".tmp" in f]
if left:
    problems.append("temporary files left: " + " ".join(left))
print("; ".join(problems))
sys.exit(1 if problems else 0)
PY
}
fail=0 tried=0
# kill at the N-th write, resume (once, or again if a resume itself is interrupted) and compare
kill_and_resume() {  # point N; returns 1 when the run was not killed (N beyond its writes)
  local out=$tmp/run-$1-$2
  HMPS_FAULT="$1:$2" run "$tmp/domain.json" --out "$out"
  local code=$?
  if [ $code -ne 137 ]; then rm -rf "$out"; return 1; fi
  tried=$((tried + 1))
  if [ ! -e "$out/checkpoint.bin" ]; then
    # killed before the first checkpoint (the run's first file): nothing to resume, and the
    # resume says so
    if run --resume "$out"; [ $? -ne 2 ] || ! tail -1 "$tmp/log" | grep -q "checkpoint"; then
      echo "FAIL $1:$2: killed before the first checkpoint, the resume did not refuse"; fail=1
    else
      echo "ok   killed at $1:$2, before the first checkpoint: the resume refuses (exit 2)"
    fi
    rm -rf "$out"
    return 0
  fi
  run --resume "$out"
  code=$?
  if [ $code -ne $ref_code ]; then
    echo "FAIL $1:$2: resume exit $code, uninterrupted $ref_code"; tail -3 "$tmp/log"; fail=1
  elif ! msg=$(same "$out"); then
    echo "FAIL $1:$2: $msg"; fail=1
  else
    echo "ok   killed at $1:$2, resumed: the uninterrupted result"
  fi
  rm -rf "$out"
  return 0
}
for point in before_rename after_rename; do
  last=0
  for n in 1 2 3 4 5 6 7 9 12 17 25 40 60 90 130 180 250 350 500 700 1000; do
    kill_and_resume $point $n || break
    last=$n
  done
  # the final writes (the report): the last N that still kills, by bisection
  lo=$last hi=$n
  while [ $((hi - lo)) -gt 1 ]; do
    mid=$(((lo + hi) / 2))
    if HMPS_FAULT="$point:$mid" run "$tmp/domain.json" --out "$tmp/probe"; [ $? -eq 137 ]; then
      lo=$mid
    else
      hi=$mid
    fi
    rm -rf "$tmp/probe"
  done
  echo "     $point: the run makes $lo atomic writes"
  for n in $((lo - 3)) $((lo - 2)) $((lo - 1)) $lo; do kill_and_resume $point $n; done
done
echo "resume_kill: $tried kills resumed"
exit $fail
