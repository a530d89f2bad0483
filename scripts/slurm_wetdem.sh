#!/usr/bin/env bash
# A Slurm batch script for one wetdem case on several nodes: one MPI rank per socket, OpenMP
# threads within it (docs/scaling.md). The run is the same, bit for bit, as on one rank; it
# writes its checkpoint on SIGTERM (Slurm sends it --signal seconds before the time limit), and
# `sbatch scripts/slurm_wetdem.sh CASE DIR` again resumes it, on any number of nodes.
#   sbatch --nodes=4 scripts/slurm_wetdem.sh cases/wet_case4.toml runs/case4
#SBATCH --job-name=wetdem
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=32
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@300
set -euo pipefail
case_file=${1:?usage: sbatch scripts/slurm_wetdem.sh CASE.toml OUT_DIR}
out=${2:?usage: sbatch scripts/slurm_wetdem.sh CASE.toml OUT_DIR}
wetdem=${WETDEM:-build/bin/wetdem}
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_PROC_BIND=close OMP_PLACES=cores
if ls "$out"/checkpoints/checkpoint_*.bin > /dev/null 2>&1; then
  args=(run --resume "$out")
else
  args=(run "$case_file" --out "$out")
fi
# (srun hands SIGTERM to every rank; rank 0 writes the checkpoint and every rank stops)
srun --cpu-bind=cores "$wetdem" "${args[@]}" --threads "$OMP_NUM_THREADS" --fixed-threads \
  --no-progress &
wait $!
