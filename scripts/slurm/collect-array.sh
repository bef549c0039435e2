#!/bin/bash
# One shard of a sharded fdbench collection per Slurm array task (docs/cluster.md).
#   sbatch --array=0-(N-1) scripts/slurm/collect-array.sh SUITE POLICY EPISODES_PER_TASK OUT_ROOT [SEED]
# writes OUT_ROOT/shard_<I>; merge them afterwards with
#   build/fdbench merge OUT_ROOT/shard_* --out OUT_ROOT/merged
#SBATCH --job-name=fdbench-collect
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=02:00:00
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SUITE POLICY EPISODES_PER_TASK OUT_ROOT [SEED]" >&2
  exit 2
fi
suite=$1 policy=$2 episodes=$3 root=$4 seed=${5:-0}
: "${SLURM_ARRAY_TASK_ID:?run this under sbatch --array}"
: "${SLURM_ARRAY_TASK_COUNT:?run this under sbatch --array}"
fdbench=${FDBENCH:-build/fdbench}
mkdir -p "$root"
exec srun "$fdbench" collect --suite "$suite" --policy "$policy" --episodes "$episodes" --seed "$seed" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --out "$root/shard_$SLURM_ARRAY_TASK_ID"
