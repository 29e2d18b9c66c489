# configs/cpu/dreamerv3.yaml (the L0 recipe: gamma 0.99, terminal_weight 3) with train ratio 128 in
# place of 64: one update every 2 env steps instead of every 4 (B 8 x T 32 = 256 replayed steps per
# update). Session 12's L1 trial: do twice the updates per env step teach the heads the out-of-road
# rows of the roundabout (docs/learning-runs.md)?
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 128
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 3
