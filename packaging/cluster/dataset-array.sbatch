#!/usr/bin/env bash
# A Poise dataset as a Slurm job array: task i makes shard i/SHARDS (every SHARDS-th work unit) into
# $OUT/shard-i; keep --array=0-(SHARDS-1). Submit it, then the merge once every task has succeeded:
#   job=$(sbatch --parsable dataset-array.sbatch)
#   sbatch --dependency=afterok:$job dataset-merge.sbatch
# The same seed and options give a merged dataset byte-identical to one process's (timing fields aside),
# whatever the number of shards. A task that fails or is preempted can simply be resubmitted
# (sbatch --array=i dataset-array.sbatch, same SHARDS): the shard resumes from its finished units.
#SBATCH --job-name=poise-dataset
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=poise-dataset-%A_%a.log
set -euo pipefail

poise=${POISE:-poise}                    # the executable (e.g. /usr/bin/poise from the .deb)
out=${OUT:-poise-dataset}                # shared folder for the shards and the merged dataset
# the dataset's options, the same for every task and for the merge
read -r -a options <<< "${DATASET_OPTIONS:---scenes table,cantilever,balance,shelf --object cube --per-scene 800 --seed 0}"

index=${SLURM_ARRAY_TASK_ID:?run as a Slurm array job (sbatch), or set SLURM_ARRAY_TASK_ID}
count=${SHARDS:-4}  # not SLURM_ARRAY_TASK_COUNT: a resubmitted task (--array=i) is an array of one
mkdir -p "$out"
exec "$poise" --no-gui dataset "${options[@]}" --threads "${SLURM_CPUS_PER_TASK:-2}" \
  --shard "$index/$count" --out "$out/shard-$index"
