# The LIDAR-AD recipe (configs/cpu/lidar-ad.yaml, session 19) with the actor gradient, terminal weight
# and terminal share of the R2-Dreamer recipe (configs/cpu/r2dreamer.yaml, session 20): REINFORCE,
# terminal_weight 3, replay_terminal_share 0.25. Session 10: REINFORCE with weight 3
# (trials/lad_d05_rf_tw3.yaml) learned L0 sooner than the pathwise gradient (100 % at 7.6k and 10.3k
# against 17.7k and 15.0k) and lost one evaluation on each seed, as R2-Dreamer did before the share
# made its actor hold 100 % on both seeds after one early loss (session 19-20). Does the share make
# this faster-learning LIDAR-AD hold the road as well?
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
terminal_weight: 3
replay_terminal_share: 0.25
actor_average_rate: 0.002
evaluated_actor: averaged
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
