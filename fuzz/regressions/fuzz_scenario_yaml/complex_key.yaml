# a straight road of 40-80 màÐMetaDrive S) after the first block; a new map per seed (parameters drawn from the seed), 3 lanes ego comes
# from the west and turns orpawn
task:
  horizon: 1000ve S) after the first blÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿock; a new map per seed (parameters drawn from the seed), 3 lanes ego comes
# from the west and turns orpawn
task:
?  horizon: 1000
seeds:
  lanes, priority main roaof 3.5 ndom exit of the last block. Density presets: 0.10 / 0.20 (default) / 0.30 (use --density).
name: straight
description: "a straight road of 40-80 m (MetaDrive S) after the first block"
map:
  blocks: "S"
  lanes: 3
  lty main roane_width: 3.5
ego:
  spawn_lane: random
  spawn_position: 5.0
traffic:
 0019]
