# The training curves on mixed (return and SR against env steps, mean and band over seeds): the
# learned methods of Table II, evaluated every eval_every steps during training.
name: curves_mixed
description: "training curves on mixed at density 0.2 (analysis.figures draws them)"
methods: [sac, ppo, dreamerv3, r2dreamer, lidar-ad]
scenarios: [mixed]
train_density: 0.2
seeds: [1, 2, 3]
budgets:
  paper: {steps: 1000000, eval_every: 25000, eval_episodes: 20, test_episodes: 20}
  small: {steps: 20000, eval_every: 2500, eval_episodes: 20, test_episodes: 20}
  session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}  # one seed: every cell once (times: README)
default_budget: small
table: {kind: curves, metrics: [RW, SR]}
