# SAC's CPU recipe (configs/cpu/sac.yaml) with 3-step returns in the critic's target (n_step: 3). On
# session 23's host the recipe's deterministic policy slowed along training and stood short of the
# goal on seeds 1, 3, 4; bench_model_sac_probe on seed 3 at 60k showed its critic overestimating the
# slow episode two-fold (Q 68 against a real discounted return of 27 at 34 km/h; 31.5 for a
# standstill worth 0) and nearly flat in the throttle. Three real rewards per target put gamma^3 on
# the bootstrap, so an overestimate carries less far and an out-of-road -5 reaches the states three
# steps before it in one update (docs/learning-runs.md, session 24).
init_alpha: 0.02
n_step: 3
