#!/usr/bin/env bash
# IDM+MOBIL over the scenario library and over imported real networks: 20 evaluation episodes per
# scenario and density, each an `lidarad eval` run under runs/idm_sweep/<scenario>_d<density>/;
# prints one table at the end.
#   bench/idm_mobil_sweep.sh [episodes] [densities...]
#   SCENARIOS="a b" bench/idm_mobil_sweep.sh ...   only these scenario files (names without .yaml)
#   IMPORTS="dir_or_file ..." bench/idm_mobil_sweep.sh ...
#       also import every *.osm (or *.osm.bz2), *.xodr and ScenarioNet *.pkl found there into
#       runs/idm_sweep/imports/ and evaluate the scenarios the importer writes, at the first
#       density only (a log replay has no density: its traffic is the log). Default:
#       ../shared/data and the OSM files of Debian packages (tests/data/MANIFEST.md); IMPORTS=""
#       for none
#   LIDARAD=path/to/lidarad   the binary (default build/apps/lidarad)
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
lidarad=${LIDARAD:-build/apps/lidarad}
episodes=${1:-20}
shift || true
densities=${*:-0.10 0.20 0.30}
first_density=${densities%% *}
out=runs/idm_sweep
mkdir -p "$out"

evaluate() {  # scenario-file name density
  local dir="$out/${2}_d$3"
  rm -rf "$dir"
  "$lidarad" eval --policy idm-mobil --scenario "$1" --episodes "$episodes" --density "$3" --out "$dir" \
    > "$dir.log" 2>&1 || echo "failed: $2 $3 (see $dir.log)" >&2
}

files=$(ls scenarios/*.yaml)
if [ -n "${SCENARIOS+set}" ]; then files=$(for n in $SCENARIOS; do echo "scenarios/$n.yaml"; done); fi
for f in $files; do
  name=$(basename "$f" .yaml)
  for d in $densities; do
    if [ "$name" = nuplan_derived ]; then  # a log replay has no density: its traffic is the log
      [ "$d" != "$first_density" ] && continue
      d=0.0
    fi
    evaluate "$f" "$name" "$d"
  done
done

imports=${IMPORTS-../shared/data /usr/share/doc/python-osmnx-doc/examples/tests/input_data}
if [ -n "$imports" ]; then
  idir="$out/imports"
  rm -rf "$idir"
  mkdir -p "$idir"
  for src in $imports; do
    [ -e "$src" ] || { echo "imports: $src is missing" >&2; continue; }
    find "$src" -type f \( -name '*.osm' -o -name '*.osm.bz2' -o -name '*.xodr' -o -name '*.pkl' \) | sort
  done | while read -r input; do
    case "$input" in
      *.osm.bz2)  # netconvert reads plain (or gzip) XML
        plain="$idir/$(basename "$input" .bz2)"
        bzip2 -dc "$input" > "$plain"
        input=$plain
        kind=osm ;;
      *.osm) kind=osm ;;
      *.xodr) kind=opendrive ;;
      */dataset_summary.pkl | */dataset_mapping.pkl) continue ;;
      *) kind=scenarionet ;;
    esac
    name=import_$(basename "$input" | sed 's/\.[^.]*$//; s/[^A-Za-z0-9]/_/g' | tr 'A-Z' 'a-z')
    if ! "$lidarad" import "$kind" "$input" --out "$idir" --name "$name" > "$idir/$name.log" 2>&1; then
      echo "import failed: $input (see $idir/$name.log)" >&2
      continue
    fi
    d=$first_density
    [ "$kind" = scenarionet ] && d=0.0
    evaluate "$idir/$name.yaml" "$name" "$d"
  done
fi

/usr/bin/python3 - "$out" <<'PY'
import json, pathlib, sys
rows = []
for p in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    j = json.loads(p.read_text())
    rows.append((j["scenario"], j["density"], j["episodes"], 100 * j["success_rate"]["mean"], 100 * j["route_completion"]["mean"],
                 j["reward"]["mean"], j["reward"]["std"], j["env_steps_per_second"]))
print(f"{'scenario':38s} {'density':>7s} {'eps':>4s} {'SR %':>6s} {'RC %':>6s} {'RW':>16s} {'steps/s':>8s}")
for r in rows:
    print(f"{r[0]:38s} {r[1]:7.2f} {r[2]:4d} {r[3]:6.1f} {r[4]:6.1f} {r[5]:8.1f} ± {r[6]:6.1f} {r[7]:8.0f}")
PY
