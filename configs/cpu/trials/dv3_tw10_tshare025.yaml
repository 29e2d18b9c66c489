# configs/cpu/dreamerv3.yaml with terminal_weight 10 (as LIDAR-AD's recipe) and replay_terminal_share 0.25.
# Session 13's L1 trial: with weight 3 the share left DreamerV3's heads 3.1-3.5 off on the terminal rows,
# where LIDAR-AD's (weight 10) came within 0.8-1.2 (docs/learning-runs.md).
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 10
replay_terminal_share: 0.25
