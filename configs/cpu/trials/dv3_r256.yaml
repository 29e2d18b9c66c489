deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 256
optimizer: {lr: 1.0e-4, warmup: 100, actor_lr_scale: 0.3}
