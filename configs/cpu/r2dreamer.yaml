# R2-Dreamer recipe for 2-core CPUs: the DreamerV3 CPU recipe (configs/cpu/dreamerv3.yaml, gamma 0.99 and
# terminal_weight 3) with a quarter of each batch's sequences drawn to end on a terminal row
# (replay_terminal_share 0.25) and an averaged actor kept as a diagnostic (actor_average_rate 0.002,
# `train --eval-averaged`; the actor stays the evaluated policy). = trials/r2_tshare025_avg.yaml since
# session 20. Why: on L0 its actor first reached >= 90 % at 5.7k (seed 1) and 5.0k (seed 2) and lost
# one evaluation on each seed (15.0k: 10 %, 17.5k: 50 %), then 100 % at every evaluation to 60k; the
# recipe before it (trials/r2_norm_g99_tw3.yaml) first reached it at 25.1k / 5.9k and lost 30.1k (0 %) /
# 12.6k (0 %) and 40.0k (35 %). L0 is still not met strictly (docs/learning-runs.md, sessions 19-20).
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
