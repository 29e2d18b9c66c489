# SAC recipe for 2-core CPUs (docs/learning-runs.md, "SAC"): SB3/CleanRL defaults except the
# temperature's start and the discount.
# - The automatic temperature starts at alpha = 0.02 instead of 1: from 1 the entropy bonus (about
#   1.4 nats per step) outweighs the driving reward of a slow car (0.1-0.3 per step), the policy
#   stays near uniform for 10k+ steps and the deterministic policy collapses (measured: eval SR
#   0/30/0/0/0 % at 5k-25k steps on straight, density 0). A fixed alpha = 0.02 learns too but one
#   of two seeds fell to 0 % at 60k.
# - gamma 0.95 instead of 0.99 (session 24): with 0.99 four of five seeds lost evaluations after 37k
#   on the host of sessions 23-24: two because the deterministic policy's throttle decayed and the
#   car coasted to a standstill short of the goal, two by leaving the road ever earlier (RC 0.9 ->
#   0.4-0.5). bench_model_sac_probe showed why the car coasts: the reward pays progress, so on an
#   empty road a throttle changes Q by 0.1-1 of ~60, while the squashed policy's entropy is -3 to -4.7
#   nats at a saturated throttle and +0.4 to +1.3 at a throttle near 0, and the automatic
#   temperature rose (0.02 -> 0.14) as the throttle saturated; the critic overestimated the slow
#   episode two-fold and preferred braking over the last metres. With a 20-step horizon a state's
#   value follows its speed (Q 6-26, 1.6-4.1 below the real return), full throttle against full
#   brake moves Q by 1.3-22 % of it (at most 4.7 % with 0.99, seed 3), and all five seeds held 100 % from
#   12.5k-15.0k to 60k at 39-42 km/h (docs/learning-runs.md, "Session 24").
init_alpha: 0.02
gamma: 0.95
