batch: 16
length: 32
train_ratio: 64
actor_grad: dynamics
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
