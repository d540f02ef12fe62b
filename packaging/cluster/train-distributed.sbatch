#!/usr/bin/env bash
# Data-parallel training with Slurm: one task per process (srun sets SLURM_PROCID and SLURM_NTASKS, which
# `train --distributed` reads), rank 0 on the first node serving the rendezvous. Resubmit with
# RESUME=<checkpoint> to continue a run (any number of tasks: the losses do not depend on it). Where a
# host's name resolves to a loopback address, set GLOO_SOCKET_IFNAME to the interface the nodes share.
#   sbatch --nodes=2 --ntasks-per-node=1 train-distributed.sbatch
#SBATCH --job-name=poise-train
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --output=poise-train-%j.log
set -euo pipefail

poise=${POISE:-poise}
data=${DATA:?set DATA to the dataset folder (shared by every node)}
model=${MODEL:-poise-model.pt}
read -r -a options <<< "${TRAIN_OPTIONS:---epochs 4000 --seed 0}"
resume=()
if [[ -n ${RESUME:-} ]]; then resume=(--resume "$RESUME"); fi

MASTER_ADDR=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
MASTER_PORT=${MASTER_PORT:-29500}
export MASTER_ADDR MASTER_PORT
# srun gives each task the job's CPUs only when asked (Slurm 22.05 and later)
srun --cpus-per-task="${SLURM_CPUS_PER_TASK:-2}" "$poise" --no-gui train --distributed --data "$data" "${options[@]}" "${resume[@]}" \
  --threads "${SLURM_CPUS_PER_TASK:-2}" --out "$model"
