# A 400 m two-way straight road, 3 lanes per direction (checked-in net).
name: straight_net
description: "multi-lane straight road, 3+3 lanes, 400 m"
map:
  net: ../networks/nets/straight.net.xml
route:
  from: east
ego:
  spawn_lane: random
  spawn_position: 5.0
  initial_speed: 0.0
traffic:
  density: 0.2
  mode: respawn
task:
  horizon: 1000
seeds:
  train: {start: 0, count: 1000}
  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,
         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]
