# The LIDAR-AD recipe of session 19 (configs/cpu/lidar-ad.yaml: the candidate with its averaged actor as
# the evaluated policy) with CAPS's temporal term in the actor loss (action_change_penalty 0.5, =
# trials/lad_inward_applied_avg_acp05.yaml evaluated by its averaged actor). Session 19: the recipe loses
# L0 evaluations on seed 2 by leaving the road a few metres before the goal, where its heads already
# predict the terminal rows (reward error 0.7-1.1 from 30k); the cars turn toward the edge over the last
# ~15 steps. On seed 1 the penalty's averaged actor held 100 % from 32.6k (session 18). Seed 2?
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
evaluated_actor: averaged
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
