#!/usr/bin/env bash
# Compares two memtube_bench binaries on one benchmark, alternating short runs so that both see
# the same load on a shared machine; prints best and median vertex attempts/s of each and their
# ratios (B / A).
#   bench/compare_builds.sh OLD_BENCH NEW_BENCH [FILTER] [ROUNDS] [THREADS]
set -euo pipefail
old_bench="$1"
new_bench="$2"
filter="${3:-^SweepCutoff/16/}"
rounds="${4:-8}"
threads="${5:-2}"

rate() {
  OMP_PROC_BIND=false "$1" --kokkos-num-threads="$threads" --benchmark_filter="$filter" \
    --benchmark_min_time=0.5 --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmarks"][0]["vertex_attempts_per_s"])'
}

old_rates=()
new_rates=()
for ((i = 0; i < rounds; ++i)); do
  old_rates+=("$(rate "$old_bench")")
  new_rates+=("$(rate "$new_bench")")
done
/usr/bin/python3 - "${old_rates[*]}" "${new_rates[*]}" "$filter" "$threads" <<'EOF'
import statistics, sys
old = [float(x) for x in sys.argv[1].split()]
new = [float(x) for x in sys.argv[2].split()]
print(f"{sys.argv[3]} threads={sys.argv[4]} rounds={len(old)}")
print(f"A: best {max(old):.3e} median {statistics.median(old):.3e}")
print(f"B: best {max(new):.3e} median {statistics.median(new):.3e}")
pairs = sorted(n / o for o, n in zip(old, new))
print(f"B/A: best-of {max(new) / max(old):.2f}, median of paired ratios {statistics.median(pairs):.2f}")
EOF
