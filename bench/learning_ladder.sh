#!/usr/bin/env bash
# The learning ladder (docs/learning-runs.md): every learner on
#   L0  straight at density 0            (60k env steps; PPO 300k)
#   L1  roundabout and t_intersection at density 0.1   (150k)
#   L2  mixed at density 0.2, the paper's training setting (200k)
# each evaluated on 20 evaluation seeds of its scenario every EVAL_EVERY steps, with the CPU recipe
# of configs/cpu/<learner>.yaml. A run directory that already holds a checkpoint is resumed (so a
# rung can be spread over sessions); a finished run is skipped. Prints the ladder table at the end.
#
#   bench/learning_ladder.sh L0 [learner ...]        default learners: sac ppo dreamerv3 r2dreamer lidar-ad
#   SEEDS="1 2" JOBS=2 STEPS=N EVAL_EVERY=N OUT=runs/ladder bench/learning_ladder.sh L1 lidar-ad
#   LIDARAD=path/to/lidarad SCENARIO_DIR=dir CONFIG_DIR=dir   another binary, scenario or recipe folder
#   SCENARIOS=roundabout bench/learning_ladder.sh L1 dreamerv3   only some of the rung's scenarios
# JOBS runs go side by side, one thread each (2 on a 2-core machine).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/train_pool.sh
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
rung=${1:?"usage: bench/learning_ladder.sh L0|L1|L2 [learner ...]"}
shift
learners=${*:-sac ppo dreamerv3 r2dreamer lidar-ad}
seeds=${SEEDS:-1 2}
jobs=${JOBS:-2}
out=${OUT:-runs/ladder}
bin=${LIDARAD:-build/apps/lidarad}
scenario_dir=${SCENARIO_DIR:-scenarios}
config_dir=${CONFIG_DIR:-configs/cpu}
case "$rung" in
  L0) scenarios="straight"; density=0.0; steps=60000 ;;
  L1) scenarios="roundabout t_intersection"; density=0.1; steps=150000 ;;
  L2) scenarios="mixed"; density=0.2; steps=200000 ;;
  *) echo "learning_ladder: unknown rung '$rung' (expected L0, L1 or L2)" >&2; exit 2 ;;
esac
if [ -n "${SCENARIOS:-}" ]; then
  for sc in $SCENARIOS; do
    case " $scenarios " in *" $sc "*) ;; *) echo "learning_ladder: $rung has no scenario '$sc' (it has: $scenarios)" >&2; exit 2 ;; esac
  done
  scenarios=$SCENARIOS
fi
[ -x "$bin" ] || { echo "learning_ladder: $bin not built (run scripts/setup.sh)" >&2; exit 2; }
commands=()
for sc in $scenarios; do
  for a in $learners; do
    cfg=$config_dir/$a.yaml
    [ -f "$cfg" ] || { echo "learning_ladder: no recipe $cfg" >&2; exit 2; }
    n=${STEPS:-$steps}
    [ "$a" = ppo ] && [ "$rung" = L0 ] && [ -z "${STEPS:-}" ] && n=300000
    every=${EVAL_EVERY:-$(( n / 24 ))}
    for s in $seeds; do
      dir=$out/$rung/${sc}_d${density}/${a}_s$s
      mkdir -p "$(dirname "$dir")"
      commands+=("$(train_command learning_ladder "$bin" "$dir" "$n" --agent "$a" --config "$cfg" \
        --scenario "$scenario_dir/$sc.yaml" --density "$density" --seed "$s" --eval-every "$every" \
        --eval-episodes 20 --log-every 2000)")
    done
  done
done
echo "learning_ladder: $rung, ${#commands[@]} runs, $jobs side by side, logs beside the run directories under $out/$rung"
run_pool "$jobs" "${commands[@]}"
/usr/bin/python3 -m analysis.ladder_table "$out/$rung"
