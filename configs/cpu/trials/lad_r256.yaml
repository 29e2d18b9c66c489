deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 256
actor_grad: dynamics
critic_context: true
optimizer: {lr: 1.0e-4, warmup: 100, actor_lr_scale: 0.3}
lidar_ad:
  rawm:
    max_residual: 0.25
    eps: 0.02
