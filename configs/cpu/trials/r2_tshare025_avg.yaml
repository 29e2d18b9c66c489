# The R2-Dreamer recipe (configs/cpu/r2dreamer.yaml) with a quarter of each batch's sequences drawn to
# end on a terminal row (replay_terminal_share 0.25, session 13) and an averaged actor scored beside it
# (actor_average_rate 0.002, `train --eval-averaged`). Session 19: R2-Dreamer's lost L0 evaluations are
# out of the road a few metres before the goal, where its reward head predicted +0.84 on the
# out-of-road row (the env pays -5) and P(continue) 0.86 (session 10); the share made LIDAR-AD's heads
# predict the terminal rows (error ~1 against 2-3.5). Does it make R2-Dreamer hold the road?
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
actor_average_rate: 0.002
