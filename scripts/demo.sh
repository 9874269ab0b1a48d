#!/usr/bin/env bash
# README main-job command: builds memtube (scripts/setup.sh), runs the demo sweep of
# configs/demo.toml (12 x 12 membranes, C0 0.6 and 0.8, 0/4/8 protein fields, 2 replicas each)
# prints what the results file holds, analyses it (CSV tables) and plots the paper's figures.
# Results go to results/demo/ (override: MEMTUBE_DEMO_DIR).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo_root/scripts/setup.sh"
out_dir="${MEMTUBE_DEMO_DIR:-$repo_root/results/demo}"
mkdir -p "$out_dir"
memtube="$repo_root/build/openmp/memtube"
export OMP_PROC_BIND=false
# The demo replaces its earlier results (--force) unless asked to --resume them.
replace=(--force)
for arg in "$@"; do [[ $arg == --resume ]] && replace=(); done
"$memtube" run "$repo_root/configs/demo.toml" --output "$out_dir/demo_results.h5" "${replace[@]}" "$@"
"$memtube" info "$out_dir/demo_results.h5"
"$memtube" analyze "$out_dir/demo_results.h5" --out "$out_dir/tables"
/usr/bin/python3 "$repo_root/tools/plot_results.py" "$out_dir/tables" --out "$out_dir/plots"
echo "demo: results in $out_dir: demo_results.h5 (docs/output.md), tables/*.csv (docs/analysis.md),"
echo "      plots/*.png|pdf, snapshots in demo_results.snapshots/ (open demo_results.xdmf in ParaView)"
