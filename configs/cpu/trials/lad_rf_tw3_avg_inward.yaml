# trials/lad_rf_tw3_avg.yaml (REINFORCE, terminal_weight 3, the averaged actor evaluated) with the
# anti-windup clamp of session 16 (rawm.clamp_gradient: inward) and nothing else of the recipe's later
# changes (no applied residual, no terminal share). Session 22: the REINFORCE trial's L1 seed 1 stayed
# at 0-10 % to 150k with the throttle at its bound on 95.7 % of the evaluation steps (du_acc >= 0.49 on
# 89.7 %: wind-up), entering the ring at 67-80 km/h and leaving it over its outer half - the failure the
# clamp removed from the recipe in session 16. Does the clamp keep the trial's early L0 driving (>= 90 %
# at 10.3k) and give it the recipe's L1?
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: reinforce
actor_max_std: 0.3
critic_context: true
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 3
actor_average_rate: 0.002
evaluated_actor: averaged
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
    clamp_gradient: inward
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
