# Table II of the paper: closed-loop performance (RW, SR) of the six methods on mixed,
# roundabout, T-intersection and the nuPlan-derived log, trained at density 0.2.
name: table2_overall
description: "Table II: six methods x four scenarios, RW and SR, trained and tested at density 0.2"
methods: [idm-mobil, sac, ppo, dreamerv3, r2dreamer, lidar-ad]
scenarios: [mixed, roundabout, t_intersection, nuplan_derived]
train_density: 0.2
test_densities: [0.2]
seeds: [1, 2, 3]
budgets:
  paper: {steps: 1000000, eval_every: 50000, eval_episodes: 20, test_episodes: 20}
  small: {steps: 20000, eval_every: 5000, eval_episodes: 20, test_episodes: 20}
  session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}  # one seed: every cell once (times: README)
default_budget: small
table: {kind: overall, metrics: [RW, SR]}
