# configs/cpu/trials/lad_inward_applied_avg.yaml with CAPS's temporal term in the actor loss
# (action_change_penalty 0.5: half the squared change of the executed command that the mode of the
# residual head composes, per imagined step, in units of the normalised return). Session 18: the
# residual head's mode chatters (du_steer flipping between about +delta and -delta every step, SD
# 0.29-0.33 per step on the empty straight road at 25k-30k), which the world model cannot see;
# does a price on it steady L0 and L1?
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
action_change_penalty: 0.5
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
    clamp_gradient: inward
    transition_residual: applied
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
