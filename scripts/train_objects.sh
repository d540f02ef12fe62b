#!/usr/bin/env bash
# Trains the shipped models for the objects beyond the cube (models/README.md, "Other objects") and writes
# their cards: for each object, a dataset of the four benchmark scenes (800 planner placements per scene,
# seed 0) and the model trained without the Table scene, evaluated on 10 seeded variations of the Table.
# usage: scripts/train_objects.sh [objects, comma-separated; default plate,bracket] [epochs; default 400]
# A run that stopped continues from models/OBJECT-table-out.ckpt when the script is run again with the same
# arguments. Two objects train at a time, one thread each (see scripts/train_models.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
objects=${1:-plate,bracket}
epochs=${2:-400}
poise=${POISE:-./build/poise}
mkdir -p models
train_object() {  # object name
  local object=$1 name="$1-table-out" data="data-$1"
  local file="scenes/objects/$object.json"
  if [ ! -f "$data/manifest.json" ]; then
    $poise --no-gui dataset --scenes scenes/table.json,scenes/cantilever.json,scenes/balance.json,scenes/shelf.json \
      --object "$file" --per-scene 800 --seed 0 --threads 1 --out "$data"
  fi
  local resume=()
  if [ -f "models/$name.ckpt" ]; then resume=(--resume "models/$name.ckpt"); fi
  $poise --no-gui train --data "$data" --exclude-scene table --epochs "$epochs" --seed 0 --threads 1 \
    --robustness-feature 50 --min-snr-gamma 5 \
    --checkpoint "models/$name.ckpt" --log "models/$name.log.csv" "${resume[@]}" --out "models/$name.pt"
  local wall
  wall=$(python3 -c 'import csv,sys; print(round(sum(float(r["seconds"]) for r in csv.DictReader(open(sys.argv[1])))))' \
    "models/$name.log.csv")
  $poise --no-gui evaluate scenes/table.json --object "$file" --model "models/$name.pt" \
    --variations 10 --count 10 --seed 0 --threads 1 --settle --preset paper --out "models/$name.evaluation.json" > /dev/null
  $poise --no-gui evaluate scenes/table.json --object "$file" --model "models/$name.pt" \
    --variations 10 --count 10 --seed 0 --threads 1 --settle --preset poise \
    --out "models/$name.sampler-steps.evaluation.json" > /dev/null
  python3 scripts/model_card.py "models/$name" "$data" table table "$epochs" "$wall" 50 "" 5 "$object" \
    "\`scripts/train_objects.sh $object $epochs\` (makes the dataset, trains, evaluates and writes this card)"
  rm -f "models/$name.ckpt"
}
pids=()
IFS=, read -ra names <<< "$objects"
for object in "${names[@]}"; do
  [ -f "scenes/objects/$object.json" ] || { echo "no object file scenes/objects/$object.json" >&2; exit 2; }
  train_object "$object" > "models/$object-table-out.train.out" 2>&1 &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
[ "$status" -eq 0 ] && rm -f models/*-table-out.train.out
exit "$status"
