# configs/cpu/dreamerv3.yaml (the L0 recipe: gamma 0.99, terminal_weight 3) with replay_terminal_share
# 0.25: 2 of the 8 sequences of every batch end on a stored terminal step. Session 13's L1 trial: do the
# reward and continue heads then keep the roundabout's out-of-road rows (docs/learning-runs.md)?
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
terminal_weight: 3
replay_terminal_share: 0.25
