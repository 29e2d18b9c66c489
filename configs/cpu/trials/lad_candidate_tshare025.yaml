# The L1 candidate (trials/lad_inward_applied_avg.yaml: inward clamp, applied residual, averaged actor)
# with the averaged actor as its evaluated policy (evaluated_actor: averaged; `train --eval-actor`
# scores the actor beside it) and a quarter of each batch's sequences drawn to end on a terminal row
# (replay_terminal_share 0.25, session 13). Session 19: the candidate loses L0 evaluations on seed 2
# by leaving the road a few metres before the goal (8-13 of 20 episodes at RC 0.86-0.92); R2-Dreamer
# with the share reached 100 % at 5k on L0 seed 1. Does the share make LIDAR-AD hold the road there?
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
evaluated_actor: averaged
replay_terminal_share: 0.25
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
