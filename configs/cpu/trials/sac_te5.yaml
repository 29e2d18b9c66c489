# SAC's CPU recipe (configs/cpu/sac.yaml) with the entropy target at -5 nats instead of -|A| = -2.
# bench_model_sac_probe (session 24) shows the squashed policy's entropy tied to its throttle: -3 to
# -4.7 nats where the throttle sits at its bound (+0.95 to +0.99), +0.5 to +1.3 where the car coasts
# or stands (throttle near 0). With the target at -2 the automatic temperature rises while the car
# drives at full throttle (alpha 0.02 -> 0.09-0.14 on the recipe's runs) and pays about
# alpha * 4 nats per step for letting the throttle fall to 0, comparable to the throttle's effect on
# the return (0.1-1 in Q across [-1, 1]): the policy coasts and, on seeds 1, 3 and 4 of session 23's
# host, stands short of the goal. A target below a saturated throttle's entropy lets it saturate
# (docs/learning-runs.md, session 24).
init_alpha: 0.02
target_entropy: -5
