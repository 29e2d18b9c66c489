# configs/cpu/lidar-ad.yaml of sessions 9-18 (the L1 LIDAR-AD recipe: delta 0.5, pathwise actor, terminal_weight 10) with
# replay_terminal_share 0.25 (2 of the 8 sequences of every batch end on a stored terminal step) for the
# world-model losses only: replay_terminal_share_actor false starts imagination, and the value losses, from
# the other 6 sequences alone.
# Session 14's L1 trial, after session 13's lad_tshare025: does the share then keep the heads without making
# the actor over-careful (docs/learning-runs.md, "Session 13" and "Session 14")?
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
replay_terminal_share: 0.25
replay_terminal_share_actor: false
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
