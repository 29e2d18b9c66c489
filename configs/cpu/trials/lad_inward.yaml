# configs/cpu/lidar-ad.yaml of sessions 9-18 (the L1 LIDAR-AD recipe: delta 0.5, eps 0.02, pathwise actor,
# terminal_weight 10) with the anti-windup clamp: RAWM's clamps of u and of the explored sample pass
# the gradient only where it points back inside the bound. Session 16's L1 trial of session 15's lead:
# with the straight-through clamps the recipe's seed 2 holds the throttle at its bound on 95 % of its
# evaluation steps at 150k, with the mode residual at +delta on 97 % of those (docs/learning-runs.md,
# "Session 15").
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
    eps: 0.02
    clamp_gradient: inward
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
