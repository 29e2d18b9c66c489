# R2-Dreamer recipe for 2-core CPUs: the DreamerV3 CPU recipe (configs/cpu/dreamerv3.yaml).
batch: 16
length: 32
train_ratio: 64
actor_grad: dynamics
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
