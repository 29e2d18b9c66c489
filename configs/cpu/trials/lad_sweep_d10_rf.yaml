# The delta sweep of issue 12: configs/cpu/lidar-ad.yaml of sessions 9-18 with max_residual (delta) 1.0, REINFORCE.
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: reinforce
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
    max_residual: 1.0
    eps: 0.02
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
