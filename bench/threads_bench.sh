#!/usr/bin/env bash
# OpenMP wait policy on an idle and on a loaded machine: the demo's first ITER iterations
# (formfind --stop-after) with the default of hmps (passive waits), the runtime's active waits,
# and one thread; REPEAT runs each, the median wall time. "Loaded": as many busy processes as
# cores (a designer's workstation doing other work). The final objectives must agree.
# (hmps re-executes itself with OMP_WAIT_POLICY=passive when the variable is unset, app/main.cpp)
# DOMAIN defaults to the demo's.
# Usage: bench/threads_bench.sh [HMPS] [ITER] [REPEAT] [DOMAIN]   (Markdown on stdout)
set -u
hmps=${1:-build/app/hmps} iter=${2:-8} repeat=${3:-3}
domain=${4:-cases/domains/cantilever_2x1x1_demo.json}
tmp=$(mktemp -d)
loaders=()
trap 'kill "${loaders[@]}" 2>/dev/null; rm -rf "$tmp"' EXIT

# median wall time [s] and the last objective of REPEAT runs: run LABEL ENV... -- ARGS...
measure() {
  local times=() objective=""
  for ((k = 0; k < repeat; ++k)); do
    rm -rf "$tmp/out"
    local t0=$(date +%s.%N)
    env "$@" "$hmps" formfind "$domain" --out "$tmp/out" --quiet --stop-after "$iter" \
      >/dev/null 2>&1
    local t1=$(date +%s.%N)
    times+=("$(echo "$t1 - $t0" | bc -l)")
    objective=$(tail -1 "$tmp/out/history.csv" | cut -d, -f2)
  done
  printf '%s %s\n' "$(printf '%s\n' "${times[@]}" | sort -g | sed -n "$(((repeat + 1) / 2))p")" \
    "$objective"
}

table() {
  local d od r orr o oo
  read -r d od < <(measure -u OMP_WAIT_POLICY)
  read -r r orr < <(measure -u OMP_WAIT_POLICY HMPS_KEEP_WAIT_POLICY=1)
  read -r o oo < <(measure -u OMP_WAIT_POLICY OMP_NUM_THREADS=1)
  printf '| %s | %.2f | %.2f | %.2f | %s |\n' "$1" "$d" "$r" "$o" \
    "$([ "$od" = "$orr" ] && echo "identical ($od)" || echo "DIFFER: $od $orr")"
}

cores=$(nproc)
echo "$domain, first $iter iterations, median of $repeat runs [s], $cores cores:"
echo
echo "| machine | hmps (passive waits, the default) | the OpenMP runtime's own waits (HMPS_KEEP_WAIT_POLICY=1) | one thread | objective after $iter iterations, both |"
echo "|---|---|---|---|---|"
table idle
for ((k = 0; k < cores; ++k)); do (while :; do :; done) & loaders+=($!); done
table "loaded ($cores busy processes)"
