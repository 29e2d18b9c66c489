# configs/cpu/trials/lad_inward_applied.yaml with an averaged actor kept beside the actor
# (actor_average_rate 0.002: an EMA of its parameters over ~500 updates, ~2,000 env steps at ratio
# 64 with B 8 x T 32). It never acts in training, so a run of this file trains exactly as one of
# lad_inward_applied.yaml; with `lidarad train --eval-averaged` every evaluation also scores the
# averaged actor's mode (eval_averaged/*). Session 17: do the L1 evaluations that swing by 75 points
# within ~350 updates (session 16) average out over the actor's recent iterates?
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
actor_average_rate: 0.002
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
    clamp_gradient: inward
    transition_residual: applied
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
