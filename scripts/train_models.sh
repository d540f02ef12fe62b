#!/usr/bin/env bash
# Trains the shipped models (models/README.md) and writes their model cards:
#   all.pt (the four benchmark scenes) and the leave-one-scene-out models table-out, cantilever-out,
#   balance-out, shelf-out; each evaluated on 10 seeded variations of its unseen scene (all.pt: Table),
#   100 samples with and without guidance.
# usage: scripts/train_models.sh [data folder] [epochs for leave-one-out] [epochs for all] [robustness cap]
#                                [min-SNR gamma] [models, comma-separated; default all five]
# A run that stopped (session end, Ctrl-C) continues from models/NAME.ckpt when the script is run again
# with the same arguments; the card's wall time is the sum of the training log's epoch times.
# Two models train at a time, one thread each: on this 2-core CPU a second torch thread speeds one run up
# by only ~5 % (bench_ml), so two single-thread runs side by side finish the five models ~1.5x sooner.
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-data}
loo_epochs=${2:-200}
all_epochs=${3:-200}
# the encoder's robustness input channel (beyond the paper; models/README.md says why): its cap in N, 0 = off
robustness_feature=${4:-50}
# the loss weighting (beyond the paper; models/README.md says why): min-SNR gamma, 0 = the paper's plain MSE
min_snr=${5:-5}
selected=${6:-table-out,cantilever-out,balance-out,shelf-out,all}
poise=${POISE:-./build/poise}
if [ ! -f "$data/manifest.json" ]; then
  $poise --no-gui dataset --scenes scenes/table.json,scenes/cantilever.json,scenes/balance.json,scenes/shelf.json \
    --object scenes/objects/cube.json --per-scene 800 --seed 0 --out "$data"
fi
mkdir -p models
train_one() {  # name, excluded scene ("" = none), unseen scene, epochs
  local name=$1 excluded=$2 unseen=$3 epochs=$4
  local resume=()
  if [ -f "models/$name.ckpt" ]; then resume=(--resume "models/$name.ckpt"); fi
  $poise --no-gui train --data "$data" ${excluded:+--exclude-scene "$excluded"} --epochs "$epochs" --seed 0 --threads 1 \
    --robustness-feature "$robustness_feature" --min-snr-gamma "$min_snr" \
    --checkpoint "models/$name.ckpt" --log "models/$name.log.csv" "${resume[@]}" --out "models/$name.pt"
  local wall
  wall=$(python3 -c 'import csv,sys; print(round(sum(float(r["seconds"]) for r in csv.DictReader(open(sys.argv[1])))))' \
    "models/$name.log.csv")
  $poise --no-gui evaluate "scenes/$unseen.json" --object scenes/objects/cube.json --model "models/$name.pt" \
    --variations 10 --count 10 --seed 0 --threads 1 --settle --preset paper --out "models/$name.evaluation.json" > /dev/null
  $poise --no-gui evaluate "scenes/$unseen.json" --object scenes/objects/cube.json --model "models/$name.pt" \
    --variations 10 --count 10 --seed 0 --threads 1 --settle --preset poise \
    --out "models/$name.sampler-steps.evaluation.json" > /dev/null
  python3 scripts/model_card.py "models/$name" "$data" "${excluded:-none}" "$unseen" "$epochs" "$wall" \
    "$robustness_feature" "" "$min_snr"
  rm -f "models/$name.ckpt"
}
spec() {  # name -> excluded scene, unseen scene, epochs
  case $1 in
    all) echo "- table $all_epochs" ;;
    *-out) echo "${1%-out} ${1%-out} $loo_epochs" ;;
    *) echo "unknown model '$1' (table-out, cantilever-out, balance-out, shelf-out, all)" >&2; return 2 ;;
  esac
}
# two at a time; fails if any fails (its output stays in models/NAME.train.out)
running=()
IFS=, read -ra names <<< "$selected"
for name in "${names[@]}"; do
  read -r excluded unseen epochs < <(spec "$name") || exit 2
  [ "$excluded" = - ] && excluded=
  train_one "$name" "$excluded" "$unseen" "$epochs" > "models/$name.train.out" 2>&1 &
  running+=($!)
  if [ ${#running[@]} -eq 2 ]; then
    wait "${running[0]}"
    running=("${running[1]}")
  fi
done
for pid in "${running[@]}"; do wait "$pid"; done
rm -f models/*.train.out
