# The DreamerV3 recipe with the world-model settings of LIDAR-AD's L1 candidate that are not RAWM
# (trials/lad_inward_applied_avg.yaml): the pathwise actor gradient, actor_max_std 0.3, the critic
# seeing the previous command (critic_context), terminal_weight 10 and an averaged actor (rate 0.002,
# scored by `train --eval-averaged`). Session 19: does DreamerV3 reach LIDAR-AD's L1 level with these,
# or is it the residual head that carries LIDAR-AD on the roundabout?
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: dynamics
actor_max_std: 0.3
critic_context: true
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 10
actor_average_rate: 0.002
