# SAC recipe for 2-core CPUs (docs/learning-runs.md, "SAC"): SB3/CleanRL defaults except the
# temperature. A fixed alpha = 0.02: with the automatic temperature starting at alpha = 1 the
# entropy bonus (about 1.4 nats per step) outweighs the driving reward of a slow car (0.1-0.3 per
# step), the policy stays near uniform for 10k+ steps and the deterministic policy collapses
# (measured: eval SR 0/30/0/0/0 % at 5k-25k steps on straight, density 0).
auto_entropy: false
init_alpha: 0.02
