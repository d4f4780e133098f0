#!/usr/bin/env bash
# The examples as a user runs them (PYTHONPATH set by ctest): each must exit 0 and write its
# files. Usage: run_examples.sh PYTHON EXAMPLES_DIR
set -euo pipefail
py=$1
ex=$2
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
"$py" "$ex/formfind_from_dict.py" "$d/demo"
for f in form.obj history.png form.png; do
  test -s "$d/demo/$f" || { echo "examples: formfind_from_dict.py wrote no $f"; exit 1; }
done
"$py" "$ex/compas_mesh.py" "$d/compas.json"
"$py" -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['vertices'] and d['faces']" \
  "$d/compas.json"
echo "examples: ok"
