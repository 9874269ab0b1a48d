#!/usr/bin/env bash
# Example Slurm batch script: one memtube rank per GPU over 4 nodes of 4 GPUs, one results file.
# Submit: sbatch configs/cluster/slurm_gpu.sh CONFIG [OUTPUT]. Resubmitting the same command
# continues the run from its last checkpoint (--resume), so a job that hit its time limit or was
# preempted goes on where it stopped. Adapt partition, account and modules to your cluster.
#SBATCH --job-name=memtube
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=4
#SBATCH --gpus-per-node=4
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
# SIGTERM 5 minutes before the time limit: every rank stops at the next step boundary and rank 0
# writes one checkpoint with status "interrupted" (docs/mpi.md).
#SBATCH --signal=TERM@300
set -euo pipefail
config=${1:?usage: sbatch slurm_gpu.sh CONFIG [OUTPUT]}
output=${2:-}
memtube=${MEMTUBE:-build/cuda/memtube}
args=(run "$config" --threads "${SLURM_CPUS_PER_TASK:-1}")
[[ -n $output ]] && args+=(--output "$output")
results=${output:-$(sed -n 's/^file *= *"\(.*\)"/\1/p' "$config" | head -1)}
# A results file from an earlier job: continue it.
[[ -n $results && -f $results ]] && args+=(--resume)
# Each rank picks the GPU local_rank mod GPUs of its node (memtube does this itself).
srun --cpu-bind=cores "$memtube" "${args[@]}"
