# The ARC-CL horizon sweep K in {1, 5, 10, 15} on mixed (the paper's figure of SR and RW against K).
name: arccl_horizon
description: "ARC-CL horizon K sweep on mixed at density 0.2"
methods:
  - {label: K1, agent: lidar-ad, set: {lidar_ad.arc.horizon: 1}}
  - {label: K5, agent: lidar-ad, set: {lidar_ad.arc.horizon: 5}}
  - {label: K10, agent: lidar-ad, set: {lidar_ad.arc.horizon: 10}}
  - {label: K15, agent: lidar-ad, set: {lidar_ad.arc.horizon: 15}}
scenarios: [mixed]
train_density: 0.2
seeds: [1, 2, 3]
budgets:
  paper: {steps: 1000000, eval_every: 50000, eval_episodes: 20, test_episodes: 20}
  small: {steps: 20000, eval_every: 5000, eval_episodes: 20, test_episodes: 20}
  session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}  # one seed: every cell once (times: README)
default_budget: small
table: {kind: horizon, metrics: [RW, SR, RC]}
