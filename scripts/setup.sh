#!/usr/bin/env bash
# Idempotent set-up: installs the Debian packages hmps needs, only those that are missing.
# Called by `make demo`, `make test` and `make bench`; safe to run any number of times.
set -euo pipefail
packages=(g++ cmake make libeigen3-dev nlohmann-json3-dev catch2 libcli11-dev libopenvdb-dev libcgal-dev
          libboost-iostreams-dev calculix-ccx python3 python3-meshio
          libjs-three chromium-headless-shell pybind11-dev python3-dev python3-numpy python3-pytest
          python3-matplotlib)
# `setup.sh --tests` (make test): ParaView's Python (pvpython, about 440 MB with its
# dependencies), which reads every export back in tests/cli/exports_check.py, and Gmsh, which
# meshes an exported surface into tetrahedra for scripts/fe_surface.py
# (tests/cli/fe_surface_check.py), and PETSc with Open MPI for the HMPS_MPI build that `make test`
# configures (tests/cli/mpi_static.sh)
if [ "${1:-}" = "--tests" ]; then
  packages+=(python3-paraview gmsh libpetsc-real-dev libopenmpi-dev openmpi-bin)
fi
# `setup.sh --sanitizers` (make test-asan, make fuzz): clang with libFuzzer and its OpenMP
if [ "${1:-}" = "--sanitizers" ]; then packages+=(clang libclang-rt-dev libomp-dev); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
