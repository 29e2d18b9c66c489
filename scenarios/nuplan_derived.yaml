# Log-reconstructed scenarios (ScenarioEnv semantics): the ScenarioNet scenario(s) below are
# imported on first use (net from the logged lanes, tracks replayed kinematically; see
# docs/importers.md). The shipped data is a Waymo-derived log in the same format ScenarioNet
# writes for nuPlan; point `scenarionet` at a folder of converted nuPlan logs to use those.
# The seed picks the scenario (seed mod number of scenarios).
name: nuplan_derived
description: "ScenarioNet log replay (nuPlan format; the bundled scene is Waymo 'overpass')"
map:
  scenarionet: ../../shared/data/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl
traffic:
  density: 0.0
  reactive: false
task:
  horizon: 199
  success: route_completion
  success_route_completion: 0.95
  out_of_road: lateral_from_path
  max_lateral_dist: 4.0
seeds:
  train: {start: 0, count: 1000}
  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,
         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]
