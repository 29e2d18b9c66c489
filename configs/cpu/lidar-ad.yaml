batch: 16
length: 32
train_ratio: 64
actor_grad: dynamics
critic_context: true
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
lidar_ad:
  rawm:
    max_residual: 0.25
    eps: 0.02
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
