#!/usr/bin/env bash
# MPI weak scaling and checkpoint cost of `memtube run` (BENCHMARKS.md, "MPI ranks"):
#  weak:       4 replicas of 30 x 30 per rank (6 fields, C0 0.8), 1 and 2 ranks, 1 thread each, 1500 steps,
#              alternated ROUNDS times; prints the vertex moves/s per rank from the MC time.
#  checkpoint: 64 replicas of 30 x 30, a checkpoint every 100 steps, on 1, 2 and 8 ranks (8 ranks
#              oversubscribe 2 cores 4x); prints the output seconds per checkpoint.
# Usage: bench/mpi_scaling.sh [MEMTUBE] [ROUNDS]   (MEMTUBE default build/openmp/memtube)
set -euo pipefail
memtube=$(realpath "${1:-build/openmp/memtube}")
rounds=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_PROC_BIND=false OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
config() {  # replicas steps checkpoint_interval
  cat <<TOML
[membrane]
nx = 30
ny = 30
link_length = 1.3
[proteins]
c0 = 0.8
epsilon2 = 6.3
count = [6]
cutoff = "auto"
[run]
steps = $2
replicas = $1
seed = 3
[output]
sample_interval = 100
checkpoint_interval = $3
TOML
}
run() {  # ranks config -> "MC seconds, output seconds"
  local ranks=$1 cfg=$2 line
  if ((ranks > 1)); then
    line=$(cd "$work" && mpirun -n "$ranks" -x OMP_PROC_BIND "$memtube" run "$cfg" -o out.h5 --force --threads 1 2>&1 | grep "completed at")
  else
    line=$(cd "$work" && "$memtube" run "$cfg" -o out.h5 --force --threads 1 2>&1 | grep "completed at")
  fi
  echo "$line" | sed -E 's/.*\(MC ([0-9.e+-]+) s.*output ([0-9.e+-]+) s\).*/\1 \2/'
}
config 4 1500 0 > "$work/weak1.toml"
config 8 1500 0 > "$work/weak2.toml"
echo "weak scaling: vertex moves/s per rank (4 replicas x 900 vertices x 1500 steps per rank)"
for ((i = 1; i <= rounds; ++i)); do
  read -r mc1 _ < <(run 1 weak1.toml)
  read -r mc2 _ < <(run 2 weak2.toml)
  awk -v a="$mc1" -v b="$mc2" 'BEGIN { m = 4 * 900 * 1500; printf "  round %d: 1 rank %.3g, 2 ranks %.3g per rank, ratio %.3f\n", '"$i"', m / a, m / b, a / b }'
done
config 64 1000 100 > "$work/ckpt.toml"
echo "checkpoint cost: 64 replicas of 30 x 30, 10 checkpoints + the final write"
for ranks in 1 2 8; do
  read -r mc out < <(run "$ranks" ckpt.toml)
  awk -v r="$ranks" -v mc="$mc" -v out="$out" 'BEGIN { printf "  %d ranks: output %.3f s per checkpoint (MC %.1f s)\n", r, out / 11, mc }'
done
