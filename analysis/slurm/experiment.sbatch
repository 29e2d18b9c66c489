#!/bin/bash
# A Slurm job array over an experiment's runs: task I of N does the runs i with i % N == I
# (analysis/run.py reads SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT). Submit from the repository
# root, with as many tasks as you want runs side by side (at most the number of runs):
#   sbatch --array=0-15 analysis/slurm/experiment.sbatch analysis/experiments/table2_overall.yaml --budget paper
# GPU runs: add `#SBATCH --gres=gpu:1` (or --gres on the command line), pass `--device cuda` after
# the file, and build lidarad against a CUDA LibTorch (README, "GPUs"). Finished runs are skipped and
# half-finished ones resume from their checkpoints, so the same command continues a cancelled array.
#SBATCH --job-name=lidarad-exp
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=48:00:00
#SBATCH --output=runs/slurm/%x-%A_%a.out
set -euo pipefail
mkdir -p runs/slurm
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
exec /usr/bin/python3 -m analysis.run "$@" --jobs 1
