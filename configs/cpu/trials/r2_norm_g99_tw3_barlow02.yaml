# R2-Dreamer: r2_norm_g99_tw3.yaml with the Barlow loss scale 0.2 for 0.05 (session 10: the decoder-free
# agents lose evaluations, DreamerV3 does not).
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
scale_barlow: 0.2
