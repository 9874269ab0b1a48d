#!/usr/bin/env bash
# README main-job command. Until the sampler lands (issues 3-4) the demo builds memtube and runs
# its self-check: lattice, topology validation, geometry and field energy on the default backend.
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo_root/scripts/setup.sh"
OMP_PROC_BIND=false "$repo_root/build/openmp/memtube" info "$@"
