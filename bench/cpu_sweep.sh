#!/usr/bin/env bash
# The CPU throughput table of BENCHMARKS.md: Sweep, SweepCutoff, SweepNoProteins and
# WidomInsertions at 1 and 2 OpenMP threads from build/openmp/memtube_bench, as Markdown rows, and
# the 1 -> 2 thread speed-up of each. The machine is shared: each round runs 1 then 2 threads
# back to back, and the table keeps the best of the rounds per benchmark and thread count (the run
# least disturbed by neighbours), with the median of the rounds next to it.
# Usage: bench/cpu_sweep.sh [ROUNDS] [extra benchmark flags]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bench="$root/build/openmp/memtube_bench"
[[ -x $bench ]] || { echo "cpu_sweep.sh: build first (scripts/setup.sh)" >&2; exit 1; }
rounds="${1:-3}"
shift || true
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for ((round = 0; round < rounds; ++round)); do
  for threads in 1 2; do
    OMP_PROC_BIND=false "$bench" --kokkos-num-threads=$threads \
      --benchmark_filter='^(Sweep|SweepCutoff|SweepNoProteins|WidomInsertions)/' --benchmark_min_time=0.5 \
      --benchmark_format=json --benchmark_out="$out/r${round}_t$threads.json" --benchmark_out_format=json \
      "$@" >/dev/null
  done
done
python3 - "$out" "$rounds" <<'PY'
import json, statistics, sys
folder, rounds = sys.argv[1], int(sys.argv[2])
def rate_key(r):
    return "vertex_attempts_per_s" if "vertex_attempts_per_s" in r else "insertions_per_s"
best, samples = {}, {}
for round_ in range(rounds):
    for threads in (1, 2):
        for r in json.load(open(f"{folder}/r{round_}_t{threads}.json"))["benchmarks"]:
            key = (r["name"].replace("/manual_time", ""), threads)
            samples.setdefault(key, []).append(r[rate_key(r)])
            if key not in best or r[rate_key(r)] > best[key][rate_key(r)]:
                best[key] = r
print(f"Best of {rounds} rounds (median of the rounds in the last column).")
print()
print("| benchmark | threads | vertex attempts/s | flip attempts/s | steps/s/replica | vertex acc. | flip acc. | exchange acc. | insertions/s | median rate |")
print("|---|---|---|---|---|---|---|---|---|---|")
for threads in (1, 2):
    for (name, t), r in best.items():
        if t != threads:
            continue
        g = lambda k: r.get(k)
        f = lambda k, fmt: (fmt % g(k)) if g(k) is not None else "-"
        print(f"| {name} | {threads} | {f('vertex_attempts_per_s', '%.3e')} | {f('flip_attempts_per_s', '%.3e')} | "
              f"{f('steps_per_s_per_replica', '%.1f')} | {f('vertex_acceptance', '%.3f')} | {f('flip_acceptance', '%.4f')} | "
              f"{f('exchange_acceptance', '%.4f')} | {f('insertions_per_s', '%.3e')} | "
              f"{statistics.median(samples[(name, t)]):.3e} |")
print()
for (name, t), r in best.items():
    if t == 1 and (name, 2) in best:
        key = rate_key(r)
        print(f"- {name}: 1 -> 2 threads speed-up {best[(name, 2)][key] / r[key]:.2f}x (best of rounds)")
PY
