# configs/cpu/lidar-ad.yaml of sessions 9-18 (the L1 LIDAR-AD recipe: delta 0.5, pathwise actor, terminal_weight 10) with
# eps 0.2 in place of 0.02: |a| <= 0.8, |u| <= atanh(0.8) = 1.10, where tanh's slope is 1 - 0.8^2 = 0.36
# (0.04 at eps 0.02). Session 15's L1 trial: L1 seed 2 of the recipe holds the throttle at the bound
# (a = 0.98) on 95 % of its evaluation steps at 150k, where the explored residual (sigma <= 0.3 delta =
# 0.15 in u) moves the action by at most ~0.006: the flat, absorbing region that spec/lidar-ad-method.md
# asks eps to avoid (docs/learning-runs.md, "Session 15").
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: dynamics
actor_max_std: 0.3
critic_context: true
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 10
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.2
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
