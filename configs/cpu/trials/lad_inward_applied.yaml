# configs/cpu/trials/lad_inward.yaml (the L1 LIDAR-AD recipe with the anti-windup clamp) with the
# applied residual as the transition's du: E_act([a_t; du_t]), replay and ARC-CL get u_t - u_{t-1}
# (0 for a residual pushing past the bound of u) instead of the sampled du. Session 16: with the
# inward clamp alone, seed 2's mode residual is still >= 0.45 (of delta 0.5) on 89 % of the steps at
# the throttle's bound at 40k; with the clamp's outward gradient blocked, the path through E_act is the
# one left on which a larger du there can look better to the actor.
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
