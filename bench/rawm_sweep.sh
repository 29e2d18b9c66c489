#!/usr/bin/env bash
# RAWM's sweep (issue 12): LIDAR-AD on L0 (`straight`, density 0) for every residual bound delta and
# both actor gradients, with configs/cpu/trials/lad_sweep_d<delta>_<grad>.yaml (the CPU recipe with
# only max_residual and actor_grad changed; dyn = the pathwise gradient of eq. 42, rf = REINFORCE),
# 20 evaluation seeds every EVAL_EVERY steps. A run directory that holds a checkpoint is resumed;
# prints the ladder table (analysis/ladder_table.py) at the end.
#
#   bench/rawm_sweep.sh                          delta 0.1 0.25 0.5 1.0 x dyn rf, seed 1, 30k steps
#   DELTAS="05 10" GRADS=dyn SEEDS="1 2" STEPS=60000 JOBS=2 OUT=runs/rawm_sweep bench/rawm_sweep.sh
#   LIDARAD=path/to/lidarad DRY_RUN=1            another binary; print the commands only
# DELTAS are the files' tags: 01 025 05 10. JOBS runs go side by side, one thread each.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/train_pool.sh
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
deltas=${DELTAS:-01 025 05 10}
grads=${GRADS:-dyn rf}
seeds=${SEEDS:-1}
steps=${STEPS:-30000}
every=${EVAL_EVERY:-2500}
jobs=${JOBS:-2}
out=${OUT:-runs/rawm_sweep}
bin=${LIDARAD:-build/apps/lidarad}
[ -n "${DRY_RUN:-}" ] || [ -x "$bin" ] || { echo "rawm_sweep: $bin not built (run scripts/setup.sh)" >&2; exit 2; }
commands=()
for d in $deltas; do
  for g in $grads; do
    cfg=configs/cpu/trials/lad_sweep_d${d}_${g}.yaml
    [ -f "$cfg" ] || { echo "rawm_sweep: no trial file $cfg (DELTAS: 01 025 05 10, GRADS: dyn rf)" >&2; exit 2; }
    for s in $seeds; do
      dir=$out/d${d}_${g}_s$s
      commands+=("$(train_command rawm_sweep "$bin" "$dir" "$steps" --agent lidar-ad --config "$cfg" \
        --scenario scenarios/straight.yaml --density 0 --seed "$s" --eval-every "$every" --eval-episodes 20 \
        --log-every 2000 --keep-eval-checkpoints)")
    done
  done
done
if [ -n "${DRY_RUN:-}" ]; then printf '%s\n' "${commands[@]}"; exit 0; fi
mkdir -p "$out"
echo "rawm_sweep: ${#commands[@]} runs, $jobs side by side, logs beside the run directories under $out"
run_pool "$jobs" "${commands[@]}"
/usr/bin/python3 -m analysis.ladder_table "$out"
