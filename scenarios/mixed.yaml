# MetaDrive's training / mixed-scene distribution: the first block plus 3 random blocks drawn from
# MetaDrive's v2 block distribution (C .3, S .1, r .1, R .1, X .15, T .15, O .1), a new map per
# seed, 3 lanes of 3.5 m. Training seeds 0..999; evaluation seeds are a fixed held-out list.
name: mixed
description: "random 3-block compositions from MetaDrive's block distribution"
map:
  num_blocks: 3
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
