#!/usr/bin/env bash
# README test command: setup (packages, Kokkos, build) then the unit tests of the OpenMP build.
# Extra arguments go to ctest (e.g. scripts/test.sh -R Sphere).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo_root/scripts/setup.sh"
cd "$repo_root/build/openmp"
ctest --output-on-failure -L unit -j "$(nproc)" "$@"
