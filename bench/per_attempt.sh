#!/usr/bin/env bash
# Per-attempt cost of one large membrane against the 30 x 30 batch (issue "large membranes"): each
# SweepLarge benchmark that matches FILTER runs between two runs of SweepCutoff/16 (separate
# processes, THREADS threads), so both see the same load on a shared machine; prints per benchmark
# the median over ROUNDS of (mean batch rate / its rate) with its acceptances (a cost per attempt
# compares the same work only when the membranes are in the same state).
#   bench/per_attempt.sh BENCH [FILTER] [ROUNDS] [THREADS]
set -euo pipefail
bench="$1"
filter="${2:-^SweepLarge/1/[0-9]+/200/}"
rounds="${3:-3}"
threads="${4:-1}"

run() {  # name-filter -> "rate vertex-acceptance flip-acceptance exchange-acceptance"
  OMP_PROC_BIND=false "$bench" --kokkos-num-threads="$threads" --benchmark_filter="$1" \
    --benchmark_min_time=0.5 --benchmark_format=json 2>/dev/null | /usr/bin/python3 -c 'import json,sys
b = json.load(sys.stdin)["benchmarks"][0]
print(b["vertex_attempts_per_s"], b["vertex_acceptance"], b["flip_acceptance"], b["exchange_acceptance"])'
}

names=$("$bench" --benchmark_list_tests --benchmark_filter="$filter" 2>/dev/null)
all=""
for ((i = 0; i < rounds; ++i)); do
  for name in $names; do
    before=$(run '^SweepCutoff/16/')
    large=$(run "^${name}\$")
    after=$(run '^SweepCutoff/16/')
    all+="$name ${before%% *} ${after%% *} $large"$'\n'
  done
done
/usr/bin/python3 - "$all" <<'PY'
import collections, statistics, sys
costs, batch, acceptances = collections.defaultdict(list), [], {}
for line in sys.argv[1].strip().splitlines():
    name, before, after, rate, *accept = line.split()
    name = name.split("/iterations")[0]
    costs[name].append((float(before) + float(after)) / 2 / float(rate))
    batch += [float(before), float(after)]
    acceptances[name] = [float(a) for a in accept]
print(f"batch SweepCutoff/16: median {statistics.median(batch):.3e} vertex attempts/s over {len(batch)} runs")
print("benchmark | per-attempt cost vs batch, median (rounds) | vertex / flip / exchange acceptance")
for name, c in costs.items():
    v, f, e = acceptances[name]
    print(f"{name} | {statistics.median(c):.2f} ({', '.join(f'{x:.2f}' for x in c)}) | {v:.3f} / {f:.4f} / {e:.4f}")
PY
