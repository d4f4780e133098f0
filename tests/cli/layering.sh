#!/usr/bin/env bash
# The library folders form layers: each may include headers of the folders before it in this
# list (and its own), never of a folder after it. Prints every violation; exit 1 if any.
set -euo pipefail
root=${1:-$(dirname "$0")/../..}
layers=(solver io geometry analysis distributed formfinding studies bench app python fuzz)
bad=0
for ((i = 0; i < ${#layers[@]}; ++i)); do
  folder=${layers[$i]}
  for ((j = i + 1; j < ${#layers[@]}; ++j)); do
    above=${layers[$j]}
    if hits=$(grep -Hn "#include \"$above/" "$root/$folder"/*.cpp "$root/$folder"/*.hpp 2>/dev/null); then
      echo "layering: $folder/ includes $above/ (a folder above it):"
      echo "$hits"
      bad=1
    fi
  done
done
[ $bad -eq 0 ] && echo "layering: ok (${layers[*]})"
exit $bad
