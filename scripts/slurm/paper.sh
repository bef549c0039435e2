#!/bin/bash
# The paper pipeline over MPI ranks under Slurm (docs/cluster.md): one rank per node, each with
# all of its node's cores as --jobs threads; rank 0 plans and runs the pipeline and hands every
# collection shard and method fit that is not cached yet to the free ranks.
#   sbatch --nodes=K scripts/slurm/paper.sh PRESET RUN_DIR [extra fdbench paper options]
# RUN_DIR must be on storage every node sees (the cache there is the ranks' only shared state).
# A resubmitted job (after a time limit, a failed node, or with another --nodes) reuses every
# finished item.
#SBATCH --job-name=fdbench-paper
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --mem=32G
#SBATCH --time=08:00:00
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --nodes=K $0 PRESET RUN_DIR [fdbench paper options]" >&2
  exit 2
fi
preset=$1 run=$2
shift 2
fdbench=${FDBENCH:-build/fdbench}
"$fdbench" --version | grep -q '^MPI: .*mpirun' || { echo "$fdbench was built without MPI (install libopenmpi-dev, rebuild)" >&2; exit 2; }
mkdir -p "$run"
# srun starts the ranks through Slurm's PMI (OpenMPI on Debian is built with PMIx support);
# `mpirun` inside the allocation works as well
exec srun --cpu-bind=none "$fdbench" paper --preset "$preset" --out "$run" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
