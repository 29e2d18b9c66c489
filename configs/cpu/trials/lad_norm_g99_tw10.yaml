# LIDAR-AD with the DreamerV3 recipe that drives L0 on most evaluations (dv3_norm_g99_tw10: obs_norm,
# gamma 0.99, terminal_weight 10, REINFORCE, held exploration), R2-Dreamer's detached DLIR
# embedding, the critic's u_{t-1} context, and the bounded residual head (delta 0.25, eps 0.02).
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: reinforce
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
