#!/usr/bin/env bash
# Thread scaling of one benchmark binary: alternates runs at 1 and at 2 threads (so that both see
# the same load on a shared machine) and prints the median vertex attempts/s of each benchmark
# that matches FILTER and the ratio 2 threads / 1 thread.
#   bench/thread_scaling.sh BENCH [FILTER] [ROUNDS]
set -euo pipefail
bench="$1"
filter="${2:-^SweepLarge(NoProteins)?/1/200/}"
rounds="${3:-3}"

rates() {
  OMP_PROC_BIND=false "$bench" --kokkos-num-threads="$1" --benchmark_filter="$filter" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys
for b in json.load(sys.stdin)["benchmarks"]: print(b["name"], b["vertex_attempts_per_s"])'
}

all=""
for ((i = 0; i < rounds; ++i)); do
  all+="$(rates 1 | sed 's/^/1 /')"$'\n'
  all+="$(rates 2 | sed 's/^/2 /')"$'\n'
done
/usr/bin/python3 - "$all" <<'PY'
import collections, statistics, sys
rates = collections.defaultdict(list)
for line in sys.argv[1].strip().splitlines():
    threads, name, rate = line.split()
    rates[(name, threads)].append(float(rate))
for name in sorted({n for n, _ in rates}):
    one, two = statistics.median(rates[(name, "1")]), statistics.median(rates[(name, "2")])
    print(f"{name}: 1 thread {one:.3e}, 2 threads {two:.3e} vertex attempts/s (medians of {len(rates[(name, '1')])}), ratio {two / one:.2f}")
PY
