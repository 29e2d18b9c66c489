# a roundabout (MetaDrive O: inner radius 15-45 m, 3 exits) after the first block; a new map per seed (parameters drawn from the seed), 3 lanes of 3.5 m, destination a
# random exit of the last block. Density presets: 0.10 / 0.20 (default) / 0.30 (use --density).
name: roundabout
description: "a roundabout (MetaDrive O: inner radius 15-45 m, 3 exits) after the first block"
map:
  blocks: "O"
  lanes: 3
  lane_width: 3.5
ego:
  spawn_lane: random
  spawn_position: 5.0
traffic:
  density: 0.2
  mode: trigger
task:
  horizon: 1000
seeds:
  train: {start: 0, count: 1000}
  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,
         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]
