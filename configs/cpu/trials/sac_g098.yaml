# SAC's CPU recipe (configs/cpu/sac.yaml) with gamma 0.98 instead of 0.99. On session 23's host the
# recipe's deterministic policy slowed along training and stood short of the goal on seeds 1, 3, 4;
# bench_model_sac_probe on seed 3 at 60k showed its critic overestimating the slow episode two-fold
# (Q 68 against a real discounted return of 27 at 34 km/h; 31.5 for a standstill worth 0) and
# nearly flat in the throttle (0.1-1 across [-1, 1]). A shorter horizon halves how far an
# overestimate carries (1 / (1 - gamma) 100 -> 50) and doubles the weight of arriving sooner
# (docs/learning-runs.md, session 24).
init_alpha: 0.02
gamma: 0.98
