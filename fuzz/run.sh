#!/usr/bin/env bash
# Runs every libFuzzer harness of fuzz/ for SECONDS each on seed corpora built from the
# repository's scenarios and nets, the real third-party files of ../shared/data (read in place,
# never copied into the repository) and a ScenarioNet import of them; prints executions and
# findings per harness. Needs a fuzz build (docs/safety.md):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DLIDARAD_FUZZ=ON \
#         -DLIDARAD_BUILD_BENCH=OFF -DLIDARAD_BUILD_PYTHON=OFF
#   cmake --build build-fuzz -j2
#   fuzz/run.sh [SECONDS] [HARNESS...]     (default 60 s, every harness built; WORK=dir keeps corpora)
# (-DLIDARAD_BUILD_MODEL=OFF builds the five harnesses that need no LibTorch, much faster)
# A finding stops that harness and leaves its input as WORK/<harness>/crash-* (or leak-*,
# timeout-*, oom-*); fuzz/regressions/
# holds the ones fixed, replayed by the normal ctest (tests/safety/fuzz_regressions_test.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
shift || true
BUILD=${BUILD:-build-fuzz}
WORK=${WORK:-/tmp/lidarad_fuzz}
SHARED=${SHARED:-../shared/data}
HARNESSES=("$@")
if [ ${#HARNESSES[@]} -eq 0 ]; then
  for h in fuzz_scenario_yaml fuzz_road_map fuzz_net_reader fuzz_track_log fuzz_block_string fuzz_scenarionet_dump \
           fuzz_agent_options fuzz_checkpoint; do
    [ -x "$BUILD/fuzz/$h" ] && HARNESSES+=("$h")
  done
fi
mkdir -p "$WORK"
# with clang the build links the shared ASan runtime (cmake/sanitizers.cmake), which libFuzzer's
# link puts after libstdc++: the order check would refuse to start; the runtime still comes first
export ASAN_OPTIONS=${ASAN_OPTIONS:-verify_asan_link_order=0}

seed() {  # seed HARNESS FILE...
  local dir="$WORK/$1/seeds"
  mkdir -p "$dir"
  shift
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$dir/$(basename "$f")"; done
  return 0
}
cut_log() {  # cut_log SRC DST: a track log or reader dump cut to the SDC and two tracks over 6
             # steps, and (a dump) 10 lanes: big inputs make every execution slow
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
if "lanes" in d:
    d["lanes"] = d["lanes"][:10]
keep = [t for t in d["tracks"] if t["id"] == d["sdc_id"]] + [t for t in d["tracks"] if t["id"] != d["sdc_id"]][:2]
for t in keep:
    for k in ("valid", "x", "y", "heading", "vx", "vy"):
        t[k] = t[k][:6]
d["tracks"], d["num_steps"] = keep, 6
json.dump(d, open(sys.argv[2], "w"))
PY
}
seed fuzz_scenario_yaml scenarios/*.yaml
seed fuzz_road_map networks/nets/*.net.xml
seed fuzz_net_reader networks/nets/*.net.xml
seed fuzz_block_string
seed fuzz_track_log
for s in "\x00SCX" "\x01rRTO" "\x02yYSC" "\x03CCCC" "\x04XTXT" "\x05O"; do printf "$s" > "$WORK/fuzz_block_string/seeds/$(echo "$s" | tr -dc 'A-Za-z')"; done
# a real track log, cut small (big inputs make every execution slow): the Waymo scene through
# lidarad import, its SDC and two other tracks over 6 steps
if [ -f "$SHARED/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl" ] && [ -x build/apps/lidarad ]; then
  if [ ! -f "$WORK/import/waymo.tracks.json" ]; then
    build/apps/lidarad import scenarionet "$SHARED/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl" \
      --out "$WORK/import" --name waymo > /dev/null
  fi
  mkdir -p "$WORK/fuzz_track_log/seeds"
  cut_log "$WORK/import/waymo.tracks.json" "$WORK/fuzz_track_log/seeds/waymo_cut.json"
fi
printf '{"dt":0.1,"num_steps":1,"sdc_id":"1","tracks":[{"id":"1","type":"VEHICLE","length":4.5,"width":2,"valid":[true],"x":[0],"y":[0],"heading":[0],"vx":[1],"vy":[0]}]}' \
  > "$WORK/fuzz_track_log/seeds/small.json"
# the ScenarioNet reader's dump of the Waymo scene, cut to 10 lanes and 3 tracks x 6 steps, and a
# two-lane dump (the shape of tests/networks/scenarionet_import_test.cpp's)
mkdir -p "$WORK/fuzz_scenarionet_dump/seeds"
if [ -f "$SHARED/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl" ]; then
  /usr/bin/python3 networks/scenarionet_reader.py dump "$SHARED/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl" \
    "$WORK/fuzz_scenarionet_dump/full.json" --default-lane-width 3.5 > /dev/null
  cut_log "$WORK/fuzz_scenarionet_dump/full.json" "$WORK/fuzz_scenarionet_dump/seeds/waymo_cut.json"
fi
printf '%s' '{"sdc_id":"1","dataset":"t","id":"s","traffic_side":"right","dt":0.1,"num_steps":2,"has_lane_topology":true,"traffic_side_votes":{"right":0,"left":0},"lanes":[{"id":"10","x":[0,20],"y":[0,0],"width":3.5,"speed_limit":null,"entry":[],"exit":["11"]},{"id":"11","x":[20,40],"y":[0,0],"width":3.5,"speed_limit":10,"entry":["10"],"exit":[]}],"tracks":[{"id":"1","valid":[true,true],"x":[1,3],"y":[0,0],"heading":[0,0],"vx":[20,20],"vy":[0,0]}]}' \
  > "$WORK/fuzz_scenarionet_dump/seeds/two_lanes.json"
# agent option files: the first byte picks the agent (apps::agent_names(): sac ppo dreamerv3
# r2dreamer lidar-ad ...), the rest is one of the recipe files
mkdir -p "$WORK/fuzz_agent_options/seeds"
agent_byte() { case "$1" in sac*) echo 0 ;; ppo*) echo 1 ;; dv3*|dreamerv3*) echo 2 ;; r2dreamer*) echo 3 ;; *) echo 4 ;; esac; }
for f in configs/cpu/*.yaml configs/cpu/trials/*.yaml; do
  b=$(agent_byte "$(basename "$f")")
  { printf "\\$(printf '%03o' "$b")"; cat "$f"; } > "$WORK/fuzz_agent_options/seeds/$(basename "$f")"
done
# a checkpoint's ppo.pt, written by the harness itself (the agent it loads into)
if [ -x "$BUILD/fuzz/fuzz_checkpoint" ]; then
  mkdir -p "$WORK/fuzz_checkpoint/seeds"
  LIDARAD_FUZZ_SEED_DIR="$WORK/fuzz_checkpoint/seeds" "$BUILD/fuzz/fuzz_checkpoint" -runs=0 > "$WORK/fuzz_checkpoint/seed.log" 2>&1 ||
    { echo "fuzz/run.sh: writing the checkpoint seed failed (see $WORK/fuzz_checkpoint/seed.log)" >&2; exit 1; }
fi
printf "%-20s %8s %12s %10s %s\n" harness seconds executions exec/s findings
for h in "${HARNESSES[@]}"; do
  bin="$BUILD/fuzz/$h"
  [ -x "$bin" ] || { echo "$h: $bin not built" >&2; exit 1; }
  mkdir -p "$WORK/$h/corpus"
  log="$WORK/$h/fuzz.log"
  # -timeout: one input may take 10 s (block strings place geometry); the first finding stops
  # the harness (its input is left as crash-*)
  ( cd "$WORK/$h" && "$OLDPWD/$bin" corpus seeds -max_total_time="$SECONDS_EACH" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 > "$log" 2>&1 ) || true
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{s += $2} END {print s + 0}')
  findings=$(find "$WORK/$h" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  printf "%-20s %8s %12s %10s %s\n" "$h" "$SECONDS_EACH" "$execs" "$((execs / SECONDS_EACH))" "$findings"
done
