#!/usr/bin/env bash
# The CPU throughput table of BENCHMARKS.md: Sweep, SweepCutoff, SweepNoProteins and
# WidomInsertions at 1 and 2 OpenMP threads from build/openmp/memtube_bench, as Markdown rows, and
# the 1 -> 2 thread speed-up of each. Usage: bench/cpu_sweep.sh [extra benchmark flags]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bench="$root/build/openmp/memtube_bench"
[[ -x $bench ]] || { echo "cpu_sweep.sh: build first (scripts/setup.sh)" >&2; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for threads in 1 2; do
  OMP_PROC_BIND=false "$bench" --kokkos-num-threads=$threads \
    --benchmark_filter='^(Sweep|SweepCutoff|SweepNoProteins|WidomInsertions)/' --benchmark_min_time=1 \
    --benchmark_format=json --benchmark_out="$out/t$threads.json" --benchmark_out_format=json "$@" >/dev/null
done
python3 - "$out/t1.json" "$out/t2.json" <<'PY'
import json, sys
runs = [{r["name"].replace("/manual_time", ""): r for r in json.load(open(p))["benchmarks"]} for p in sys.argv[1:]]
print("| benchmark | threads | vertex attempts/s | flip attempts/s | steps/s/replica | vertex acc. | flip acc. | exchange acc. | insertions/s |")
print("|---|---|---|---|---|---|---|---|---|")
for threads, table in zip((1, 2), runs):
    for name, r in table.items():
        g = lambda k: r.get(k)
        f = lambda k, fmt: (fmt % g(k)) if g(k) is not None else "-"
        print(f"| {name} | {threads} | {f('vertex_attempts_per_s', '%.3e')} | {f('flip_attempts_per_s', '%.3e')} | "
              f"{f('steps_per_s_per_replica', '%.1f')} | {f('vertex_acceptance', '%.3f')} | {f('flip_acceptance', '%.4f')} | "
              f"{f('exchange_acceptance', '%.4f')} | {f('insertions_per_s', '%.3e')} |")
print()
for name in runs[0]:
    key = "vertex_attempts_per_s" if "vertex_attempts_per_s" in runs[0][name] else "insertions_per_s"
    if name in runs[1]:
        print(f"- {name}: 1 -> 2 threads speed-up {runs[1][name][key] / runs[0][name][key]:.2f}x")
PY
