#!/usr/bin/env bash
# Trains the shipped models (models/README.md) and writes their model cards:
#   all.pt (the four benchmark scenes) and the leave-one-scene-out models table-out, cantilever-out,
#   balance-out, shelf-out; each evaluated on 10 seeded variations of its unseen scene (all.pt: Table),
#   100 samples with and without guidance.
# usage: scripts/train_models.sh [data folder] [epochs for leave-one-out] [epochs for all] [robustness cap]
#                                [min-SNR gamma]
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
poise=./build/poise
if [ ! -f "$data/manifest.json" ]; then
  $poise --no-gui dataset --scenes scenes/table.json,scenes/cantilever.json,scenes/balance.json,scenes/shelf.json \
    --object scenes/objects/cube.json --per-scene 800 --seed 0 --out "$data"
fi
mkdir -p models
train_one() {  # name, excluded scene ("" = none), unseen scene, epochs
  local name=$1 excluded=$2 unseen=$3 epochs=$4
  local start end
  start=$(date +%s)
  $poise --no-gui train --data "$data" ${excluded:+--exclude-scene "$excluded"} --epochs "$epochs" --seed 0 --threads 1 \
    --robustness-feature "$robustness_feature" --min-snr-gamma "$min_snr" \
    --checkpoint "models/$name.ckpt" --log "models/$name.log.csv" --out "models/$name.pt"
  end=$(date +%s)
  $poise --no-gui evaluate "scenes/$unseen.json" --object scenes/objects/cube.json --model "models/$name.pt" \
    --variations 10 --count 10 --seed 0 --threads 1 --settle --out "models/$name.evaluation.json" > /dev/null
  python3 scripts/model_card.py "models/$name" "$data" "${excluded:-none}" "$unseen" "$epochs" $((end - start)) \
    "$robustness_feature" "" "$min_snr"
  rm -f "models/$name.ckpt"
}
pair() {  # trains two models side by side; fails if either fails (its output stays in models/NAME.train.out)
  train_one $1 $2 $3 "$4" > "models/$1.train.out" 2>&1 &
  local a=$!
  train_one $5 $6 $7 "$8" > "models/$5.train.out" 2>&1 &
  local b=$!
  wait $a
  wait $b
}
pair table-out table table "$loo_epochs" cantilever-out cantilever cantilever "$loo_epochs"
pair balance-out balance balance "$loo_epochs" shelf-out shelf shelf "$loo_epochs"
train_one all "" table "$all_epochs"
rm -f models/*.train.out
