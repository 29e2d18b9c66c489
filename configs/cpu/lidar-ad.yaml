# LIDAR-AD recipe for 2-core CPUs: the model size and schedule of the DreamerV3 CPU recipe
# (configs/cpu/dreamerv3.yaml: deter 128, hidden 64, units 64, B 8 x T 32, train ratio 64, lr 3e-4,
# obs_norm, held exploration), so that the tables compare the methods at equal size and budget,
# plus gamma 0.99 and terminal_weight 10 (DreamerV3's recipe has 3 since session 10; LIDAR-AD with 3
# lost seven evaluations of L0 seed 1 in session 9, trials/lad_d05_tw3.yaml), the
# critic's u_{t-1} context, R2-Dreamer's detached DLIR embedding, the bounded residual head
# (delta 0.5, eps 0.02), the paper's pathwise actor gradient (eq. 42) and a residual noise of at
# most 0.3 delta (= configs/cpu/trials/lad_sweep_d05_dyn.yaml). Why delta 0.5 (docs/learning-runs.md,
# session 9): on L0 seed 2, delta 0.25 had SR 0-5 % at every evaluation to 30k but one (60 % at
# 22.5k) and drove at 2-8 km/h to 18k; delta 0.5 reached 100 % at 15k and held it. With REINFORCE
# and noise up to 1 delta it stood still (session 8).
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
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
