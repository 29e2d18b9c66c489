# SAC recipe for 2-core CPUs (docs/learning-runs.md, "SAC"): SB3/CleanRL defaults except the
# temperature's start. The automatic temperature starts at alpha = 0.02 instead of 1: from 1 the
# entropy bonus (about 1.4 nats per step) outweighs the driving reward of a slow car (0.1-0.3 per
# step), the policy stays near uniform for 10k+ steps and the deterministic policy collapses
# (measured: eval SR 0/30/0/0/0 % at 5k-25k steps on straight, density 0). A fixed alpha = 0.02
# learns too but one of two seeds fell to 0 % at 60k (docs/learning-runs.md).
init_alpha: 0.02
