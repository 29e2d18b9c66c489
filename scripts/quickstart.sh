#!/usr/bin/env bash
# The first command for a new user: set everything up, then run the main job on the built-in
# default scenario (the checked-in roundabout) and write runs/quickstart/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
rm -rf runs/quickstart
build/apps/lidarad eval --policy idm-mobil --scenario scenarios/roundabout_net.yaml --episodes 5 --out runs/quickstart
