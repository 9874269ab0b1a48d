#!/usr/bin/env bash
# README main-job command: builds memtube (scripts/setup.sh), then
#  1. the demo sweep of configs/demo.toml (12 x 12 membranes, C0 0.6 and 0.8, 0/4/8 protein
#     fields, 2 replicas each; plain Widom),
#  2. one staged-insertion point, configs/demo_staged.toml (8 x 8, C0 0.4: converges in a few
#     minutes, with plain Widom on the same chains beside it),
# prints what each results file holds, analyses them (CSV tables), plots the paper's figures and
# the free-energy diagnostics, renders the snapshots to PNG, and ends with the staged mu_ex next to
# plain Widom's. Results go to results/demo/ (override: MEMTUBE_DEMO_DIR).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo_root/scripts/setup.sh"
out_dir="${MEMTUBE_DEMO_DIR:-$repo_root/results/demo}"
mkdir -p "$out_dir"
memtube="$repo_root/build/openmp/memtube"
python_env="$repo_root/build/python-env/bin/python"
export OMP_PROC_BIND=false
# The demo replaces its earlier results (--force) unless asked to --resume them.
replace=(--force)
for arg in "$@"; do [[ $arg == --resume ]] && replace=(); done
for name in demo_results demo_staged; do
  config="$repo_root/configs/demo.toml"
  [[ $name == demo_staged ]] && config="$repo_root/configs/demo_staged.toml"
  tables="$out_dir/tables"
  plots="$out_dir/plots"
  [[ $name == demo_staged ]] && tables="$out_dir/staged_tables" && plots="$out_dir/staged_plots"
  "$memtube" run "$config" --output "$out_dir/$name.h5" "${replace[@]}" "$@"
  "$memtube" info "$out_dir/$name.h5"
  "$memtube" analyze "$out_dir/$name.h5" --out "$tables"
  /usr/bin/python3 "$repo_root/tools/plot_results.py" "$tables" --out "$plots"
  "$python_env" "$repo_root/tools/render_snapshots.py" "$out_dir/$name.h5" --out "$plots/snapshots"
done
echo "demo: results in $out_dir: demo_results.h5 and demo_staged.h5 (docs/output.md; read them in Python"
echo "      with build/python-env/bin/python, docs/python.md), tables/ and staged_tables/ (docs/analysis.md),"
echo "      plots/ and staged_plots/ (free_energy.png: overlap, Delta F, <du/dlambda>, convergence, replica flow;"
echo "      snapshots/collage.png: the membranes coloured by H0), *.xdmf for ParaView"
echo
echo "demo: mu_ex of one test field by staged insertion, and by plain Widom on the same chains:"
/usr/bin/python3 "$repo_root/tools/staged_summary.py" "$out_dir/staged_tables"
