# A four-arm roundabout (ring radius 25 m, 2 lanes), entering from the west arm; the exit is drawn
# per seed among the other arms (checked-in net).
name: roundabout_net
description: "four-arm roundabout, 2 lanes, ring radius 25 m"
map:
  net: ../networks/nets/roundabout.net.xml
route:
  from: in_w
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
