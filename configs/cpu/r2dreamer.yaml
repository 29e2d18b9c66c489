# R2-Dreamer recipe for 2-core CPUs: the DreamerV3 CPU recipe (configs/cpu/dreamerv3.yaml, with gamma 0.99 and
# terminal_weight 3 since session 10 = trials/r2_norm_g99_tw3.yaml). L0 is not met with it: both seeds lose
# evaluations after their first SR >= 90 % (docs/learning-runs.md, session 10).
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
