# DreamerV3 recipe for 2-core CPUs (issue 12, docs/learning-runs.md): small model (deter 128, hidden 64,
# units 64), B 8 x T 32, train ratio 64, lr 3e-4 with 50 warm-up updates, actor lr x 0.3, held random
# exploration for 5,000 steps, obs_norm, gamma 0.99 and terminal_weight 3 (= trials/dv3_norm_g99_tw3.yaml,
# L0 on seeds 1 and 2: SR >= 90 % from 5.9k / 6.0k, never below 80 % after, to 60k).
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
