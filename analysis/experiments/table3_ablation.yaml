# Table III: the full model and its four ablations on mixed (RW SR RC AS SD LCD nAUC@1M; nAUC
# over the budget's steps: 10^6 at the paper's budget).
name: table3_ablation
description: "Table III: LIDAR-AD and its ablations on mixed at density 0.2"
methods: [lidar-ad, lidar-ad-no-dlir, lidar-ad-no-resact, lidar-ad-no-rawm-emb, lidar-ad-no-arc]
scenarios: [mixed]
train_density: 0.2
seeds: [1, 2, 3]
configs: {lidar-ad-no-dlir: configs/cpu/lidar-ad.yaml, lidar-ad-no-resact: configs/cpu/lidar-ad.yaml,
          lidar-ad-no-rawm-emb: configs/cpu/lidar-ad.yaml, lidar-ad-no-arc: configs/cpu/lidar-ad.yaml}
budgets:
  paper: {steps: 1000000, eval_every: 50000, eval_episodes: 20, test_episodes: 20}
  small: {steps: 20000, eval_every: 5000, eval_episodes: 20, test_episodes: 20}
  session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}  # one seed: every cell once (times: README)
default_budget: small
table: {kind: ablation, metrics: [RW, SR, RC, AS, SD, LCD, nAUC]}
