# Session 10's fastest-learning LIDAR-AD (trials/lad_d05_rf_tw3.yaml: REINFORCE, terminal_weight 3; on L0
# 100 % at 7.6k / 10.3k, then one lost evaluation per seed) with the averaged actor (rate 0.002) as the
# evaluated policy, and without the three later changes (the inward clamp, the applied residual, the
# terminal share) that session 20's trials/lad_rf_tw3_tshare.yaml added to it and that stood still to
# 28k. Session 21 saw the recipe's actor stop at the road's edge, pointed off the road, at 7.7k and
# 10.8k (it turns 23-43 degrees off the lane within ~60 steps of the start): does this one steer
# sooner, and does the averaged actor hold the road after it? Session 21, L0 seeds 1 and 2: >= 90 % at 10.3k on both (the
# recipe: 25.1k / 27.6k), AS above 10 km/h after 10k, then one lost evaluation per seed (75 % at
# 27.6k, 0 % at 35.1k), 95-100 % at all the others to 60k. L1 (sessions 21-22, to 150k): seed 1 0-10 %
# throughout (the throttle wound up at its bound, out over the ring's outer half), seed 2 best 85 %;
# the two seeds' mean at most 47.5 % (the recipe's: 87.5 %). Not the recipe.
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
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
