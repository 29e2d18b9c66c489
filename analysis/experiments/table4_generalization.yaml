# Table IV: trained at density 0.2, tested on mixed, T-intersection and roundabout at 0.1, 0.2 and
# 0.3 (SR and RC) for DreamerV3, R2-Dreamer and LIDAR-AD.
name: table4_generalization
description: "Table IV: traffic-density generalisation, train 0.2, test 0.1 / 0.2 / 0.3"
methods: [dreamerv3, r2dreamer, lidar-ad]
scenarios: [mixed, t_intersection, roundabout]
train_density: 0.2
test_densities: [0.1, 0.2, 0.3]
seeds: [1, 2, 3]
budgets:
  paper: {steps: 1000000, eval_every: 50000, eval_episodes: 20, test_episodes: 20}
  small: {steps: 20000, eval_every: 5000, eval_episodes: 20, test_episodes: 20}
  session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}  # one seed: every cell once (times: README)
default_budget: small
table: {kind: generalization, metrics: [SR, RC]}
