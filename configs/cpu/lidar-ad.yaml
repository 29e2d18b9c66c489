# LIDAR-AD recipe for 2-core CPUs (since session 19; docs/learning-runs.md, "Recipes" and "Session 19").
# The model size and schedule of the DreamerV3 CPU recipe (configs/cpu/dreamerv3.yaml: deter 128,
# hidden 64, units 64, B 8 x T 32, train ratio 64, lr 3e-4, obs_norm, held exploration), so that the
# tables compare the methods at equal size and budget, plus:
# - gamma 0.99 and terminal_weight 10 (with 3 LIDAR-AD lost seven evaluations of L0 seed 1, session 9);
# - the critic's u_{t-1} context, R2-Dreamer's detached DLIR embedding, the paper's pathwise actor
#   gradient (eq. 42) and a residual noise of at most 0.3 delta;
# - the bounded residual head with delta 0.5, eps 0.02 (session 9: delta 0.25 drove at 2-8 km/h to 18k
#   on L0 seed 2, delta 0.5 reached 100 % at 15k);
# - the anti-windup clamp (clamp_gradient: inward, session 16: the residual head no longer pins du at
#   +delta) and the applied residual as the transition's input (transition_residual: applied, session 17);
# - an averaged actor (actor_average_rate 0.002: an EMA of the actor's weights over ~500 updates, ~2,000
#   env steps) as the evaluated policy (evaluated_actor: averaged); training acts with the actor.
# Evidence (L1, roundabout at density 0.1, two seeds): the averaged actor's mean SR reached 75.0 % at
# 118.75k and 87.5 % at 137.5k (50 % at 150k); the recipe of sessions 9-18 (trials/lad_sweep_d05_dyn.yaml)
# reached a mean of 40 % at 150k. L0 is met by neither on two seeds: this one on seed 1 (>= 90 % from
# 27.6k, >= 85 % after), not on seed 2 (>= 90 % from 25.1k, then 60 % at 27.5k and 25 % at 52.5k, 100 %
# at the other 12); the old one on seed 2, not on seed 1 (0, 0, 5 % at 20.8k-25.1k).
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
