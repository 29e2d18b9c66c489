# The R2-Dreamer recipe (configs/cpu/r2dreamer.yaml) with an averaged actor (actor_average_rate 0.002,
# an EMA of the actor's weights over ~500 updates) scored beside it by `train --eval-averaged`.
# Session 19: R2-Dreamer misses L0 by losing one or two evaluations after its first SR >= 90 %
# (leaving the road a few metres before the goal); does the averaged actor hold the road?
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
actor_average_rate: 0.002
