# R2-Dreamer with the DreamerV3 trial recipe dv3_norm_g99_tw3 (obs_norm, gamma 0.99,
# terminal_weight 3, REINFORCE, held exploration for 5,000 steps).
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
