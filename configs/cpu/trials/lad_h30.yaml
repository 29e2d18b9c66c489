# configs/cpu/lidar-ad.yaml of sessions 9-18 (the L1 LIDAR-AD recipe) with an imagination horizon of 30 steps (3 s) in place of
# 15 (1.5 s). Session 15's L1 trial: on roundabout seed 2 the recipe (and lad_eps02) drives into the ring at
# 70-80 km/h with the throttle at its bound and leaves it on the outside; at 80 km/h the 15 imagined steps
# reach 33 m ahead, so the crash in the ring lies beyond the actor's imagination on most of the approach and
# only the critic's value at the horizon can tell it (docs/learning-runs.md, "Session 15").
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
horizon: 30
terminal_weight: 10
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
