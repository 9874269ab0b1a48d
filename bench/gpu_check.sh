#!/usr/bin/env bash
# GPU check (issue 6): on a machine with an NVIDIA GPU and nothing installed, with the CUDA build
# carried over, runs (1) the unit tests of the CUDA build, (2) the same config on the CUDA and
# the OpenMP backend and compares energy, A/A_p, acceptance and mu_ex within error bars, and
# (3) the throughput benchmarks up to R = 16384 replicas, (4) one large membrane per replica team
# (issue "large membranes") on CUDA and on this machine's CPU cores, then prints short tables.
#
# Prepare here (no GPU needed):  scripts/setup.sh && scripts/setup.sh --cuda &&
#   scripts/bundle_runtime.sh build/cuda && scripts/bundle_runtime.sh build/openmp build/cuda/runtime-libs
# Carry: build/cuda/memtube build/cuda/memtube_bench build/cuda/tests/memtube_tests
#   build/cuda/tests/memtube_host_tests build/cuda/runtime-libs build/openmp/memtube
#   build/openmp/memtube_bench (about 48 MB). Results go to $OUT (or gpu_check_out/).
#   MEMTUBE_CHECK_BUILD=build/openmp runs the same script on a CPU (everything but the GPU
#   itself), as a dry run.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cuda="$root/${MEMTUBE_CHECK_BUILD:-build/cuda}"
openmp="$root/build/openmp"
out="${OUT:-$root/gpu_check_out}"
mkdir -p "$out"
status=0
note() { echo "gpu_check: $*" | tee -a "$out/summary.txt"; }
: >"$out/summary.txt"

for f in "$cuda/memtube" "$cuda/memtube_bench" "$cuda/tests/memtube_tests"; do
  [[ -x $f ]] || { echo "gpu_check: missing $f (see the header of this script)" >&2; exit 2; }
done
export LD_LIBRARY_PATH="$cuda/runtime-libs:${LD_LIBRARY_PATH:-}"
export OMP_PROC_BIND=false
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >"$out/gpu.txt" 2>&1 ||
  echo "no nvidia-smi (a CPU dry run?)" >"$out/gpu.txt"
note "GPU: $(cat "$out/gpu.txt")"
"$cuda/memtube" --version | tee -a "$out/summary.txt"

# 1. Unit tests on the CUDA build (typed tests run on every backend the build has).
if timeout 240 "$cuda/tests/memtube_tests" --gtest_brief=1 >"$out/cuda_tests.log" 2>&1; then
  note "CUDA unit tests: $(grep -E '^\[  PASSED  \]' "$out/cuda_tests.log" | tail -1)"
else
  note "CUDA unit tests FAILED:"; grep -E '^\[  FAILED' "$out/cuda_tests.log" | head -20 | tee -a "$out/summary.txt"
  status=1
fi
if [[ -x $cuda/tests/memtube_host_tests ]]; then
  timeout 60 "$cuda/tests/memtube_host_tests" --gtest_brief=1 >"$out/host_tests.log" 2>&1 &&
    note "host tests: passed" || { note "host tests FAILED"; status=1; }
fi

# 2. Same config on both backends: statistics must agree.
config="$root/configs/validation/gpu_compare.toml"
start=$SECONDS
timeout 400 "$cuda/memtube" run "$config" --output "$out/compare_cuda.h5" >"$out/compare_cuda.log" 2>&1 ||
  { note "CUDA comparison run failed: $(tail -2 "$out/compare_cuda.log")"; status=1; }
cuda_seconds=$((SECONDS - start))
if [[ -x $openmp/memtube ]]; then
  start=$SECONDS
  timeout 400 "$openmp/memtube" run "$config" --threads "$(nproc)" --output "$out/compare_openmp.h5" \
    >"$out/compare_openmp.log" 2>&1 || { note "OpenMP comparison run failed"; status=1; }
  openmp_seconds=$((SECONDS - start))
  note "comparison config: CUDA ${cuda_seconds} s ($("$cuda/memtube" info "$out/compare_cuda.h5" | grep status:)), OpenMP ($(nproc) threads) ${openmp_seconds} s ($("$cuda/memtube" info "$out/compare_openmp.h5" | grep status:))"
  "$cuda/memtube" analyze "$out/compare_cuda.h5" --out "$out/tables_cuda" >/dev/null &&
    "$cuda/memtube" analyze "$out/compare_openmp.h5" --out "$out/tables_openmp" >/dev/null &&
    python3 "$root/tools/compare_backends.py" "$out/tables_cuda" "$out/tables_openmp" --names CUDA OpenMP \
      | tee "$out/compare.txt" | tail -12 || status=1
fi

# 3. Throughput over the replica count.
timeout 300 "$cuda/memtube_bench" --benchmark_filter='^(Sweep|SweepCutoff|WidomInsertions)/' \
  --benchmark_min_time=0.3 --benchmark_format=json --benchmark_out="$out/bench.json" \
  --benchmark_out_format=json >"$out/bench.log" 2>&1 || { note "benchmark failed: $(tail -3 "$out/bench.log")"; status=1; }
python3 - "$out/bench.json" <<'PY' | tee -a "$out/summary.txt"
import json, sys
try:
    runs = json.load(open(sys.argv[1]))["benchmarks"]
except Exception as error:
    print(f"no benchmark results: {error}"); sys.exit(0)
print(f"{'benchmark':<28} {'vertex att/s':>13} {'flip att/s':>12} {'steps/s/rep':>12} {'acc v':>6} {'acc f':>7} {'ins/s':>10}")
for r in runs:
    c = lambda k: r.get(k, float('nan'))
    print(f"{r['name'].replace('/manual_time',''):<28} {c('vertex_attempts_per_s'):>13.3e} {c('flip_attempts_per_s'):>12.3e}"
          f" {c('steps_per_s_per_replica'):>12.1f} {c('vertex_acceptance'):>6.3f} {c('flip_acceptance'):>7.4f} {c('insertions_per_s'):>10.3e}")
PY
# 4. One large membrane, the warp of its team on many cells (200 warm-up steps, as the CPU
#    per-attempt comparison in BENCHMARKS.md), and the same benchmarks on all CPU cores here.
#    Each run alone under its own limit: a slow one loses only its row.
large_rate() {  # binary, benchmark, extra args -> "vertex attempts/s" or "timeout"
  timeout 150 "$1" --benchmark_filter="^$2/" --benchmark_format=json "${@:3}" 2>/dev/null |
    python3 -c 'import json,sys; print("%.3e" % json.load(sys.stdin)["benchmarks"][0]["vertex_attempts_per_s"])' \
      2>/dev/null || echo "timeout"
}
note "one large membrane: benchmark, CUDA, OpenMP ($(nproc) threads) vertex attempts/s"
for name in SweepLarge/1/100/200 SweepLarge/1/200/200 SweepLargeNoProteins/1/200/200; do
  cpu="-"
  [[ -x $openmp/memtube_bench ]] && cpu=$(large_rate "$openmp/memtube_bench" "$name" --kokkos-num-threads="$(nproc)")
  note "  $name $(large_rate "$cuda/memtube_bench" "$name") $cpu"
done
# The 2-thread / 1-thread ratio of one 200 x 200 replica on a quieter machine than the CI VM.
if [[ -x $openmp/memtube_bench ]]; then
  one=$(large_rate "$openmp/memtube_bench" SweepLarge/1/200/200 --kokkos-num-threads=1)
  two=$(large_rate "$openmp/memtube_bench" SweepLarge/1/200/200 --kokkos-num-threads=2)
  note "  SweepLarge/1/200/200 on OpenMP: 1 thread $one, 2 threads $two"
fi
note "done (status $status); files in $out"
exit $status
