#!/usr/bin/env bash
# Rebuilds the checked-in test nets (networks/nets/*.net.xml) from the plain XML in this folder.
set -euo pipefail
cd "$(dirname "$0")"
python3 make_roundabout.py
for n in straight single_lane roundabout t_intersection; do
  netconvert --node-files "$n.nod.xml" --edge-files "$n.edg.xml" --output-file "../$n.net.xml" \
    --no-turnarounds true --offset.disable-normalization true --junctions.corner-detail 8 \
    --default.lanewidth 3.5 --default.junctions.radius 10 --no-warnings true --output.street-names false
done
