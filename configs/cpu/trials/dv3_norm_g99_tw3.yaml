# DreamerV3: dv3_norm_g99_tw10 with terminal_weight 3 instead of 10 (session 8's probe: the weight
# of 10 may push the success head's boundary into the approach; docs/learning-runs.md).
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
