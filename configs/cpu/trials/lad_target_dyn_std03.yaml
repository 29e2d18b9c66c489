# lad_norm_g99_tw10 with the pathwise actor gradient through the imagined dynamics (eq. 42) and a
# residual noise of at most 0.3 delta (actor_max_std 0.3): the sampled residuals are a random walk
# on u, so their spread sets how fast the exploring policy drifts off the road.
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
    max_residual: 0.25
    eps: 0.02
  dlir:
    detach_embedding: true
