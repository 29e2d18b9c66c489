# A T-intersection: 2+2 lane main road west-east with a 2+2 lane arm to the south; the ego comes
# from the west and turns or goes straight as drawn per seed (checked-in net).
name: t_intersection_net
description: "T-intersection, 2+2 lanes, priority main road"
map:
  net: ../networks/nets/t_intersection.net.xml
route:
  from: w_in
ego:
  spawn_lane: random
  spawn_position: 5.0
traffic:
  density: 0.2
  mode: respawn
task:
  horizon: 1000
seeds:
  train: {start: 0, count: 1000}
  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,
         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]
