#!/usr/bin/env bash
# IDM+MOBIL over the scenario library: 20 evaluation episodes per scenario and density, each an
# `lidarad eval` run under runs/idm_sweep/<scenario>_d<density>/; prints one table at the end.
#   bench/idm_mobil_sweep.sh [episodes] [densities...]
#   SCENARIOS="a b" bench/idm_mobil_sweep.sh ...   only these scenario files (names without .yaml)
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
episodes=${1:-20}
shift || true
densities=${*:-0.10 0.20 0.30}
out=runs/idm_sweep
mkdir -p "$out"
files=$(ls scenarios/*.yaml)
if [ -n "${SCENARIOS:-}" ]; then files=$(for n in $SCENARIOS; do echo "scenarios/$n.yaml"; done); fi
for f in $files; do
  name=$(basename "$f" .yaml)
  for d in $densities; do
    dd=$d
    if [ "$name" = nuplan_derived ]; then  # a log replay has no density: its traffic is the log
      [ "$d" != "0.10" ] && continue
      dd=0.0
    fi
    dir="$out/${name}_d$dd"
    rm -rf "$dir"
    build/apps/lidarad eval --policy idm-mobil --scenario "$f" --episodes "$episodes" --density "$dd" --out "$dir" > "$dir.log" 2>&1 || echo "failed: $name $d" >&2
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, pathlib, sys
rows = []
for p in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    j = json.loads(p.read_text())
    rows.append((j["scenario"], j["density"], j["episodes"], 100 * j["success_rate"]["mean"], 100 * j["route_completion"]["mean"],
                 j["reward"]["mean"], j["reward"]["std"], j["env_steps_per_second"]))
print(f"{'scenario':22s} {'density':>7s} {'eps':>4s} {'SR %':>6s} {'RC %':>6s} {'RW':>16s} {'steps/s':>8s}")
for r in rows:
    print(f"{r[0]:22s} {r[1]:7.2f} {r[2]:4d} {r[3]:6.1f} {r[4]:6.1f} {r[5]:8.1f} ± {r[6]:6.1f} {r[7]:8.0f}")
PY
