#!/usr/bin/env bash
# The last step of dataset-array.sbatch: joins its shards into $OUT/dataset (written once complete).
#   sbatch --dependency=afterok:<array job id> dataset-merge.sbatch
#SBATCH --job-name=poise-dataset-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=poise-dataset-merge-%j.log
set -euo pipefail

poise=${POISE:-poise}
out=${OUT:-poise-dataset}
shopt -s nullglob
shards=("$out"/shard-*)
if ((${#shards[@]} == 0)); then
  echo "dataset-merge: no shard folders in $out (run dataset-array.sbatch first)" >&2
  exit 2
fi
exec "$poise" --no-gui dataset merge --out "$out/dataset" "${shards[@]}"
