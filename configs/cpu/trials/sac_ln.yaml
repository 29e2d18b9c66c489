# SAC's CPU recipe (configs/cpu/sac.yaml) with layer-normalised critics (critic_layer_norm: Linear ->
# LayerNorm -> ReLU in both hidden layers of the Q nets, as RLPD's critic). On session 23's host the
# recipe's deterministic policy slowed along training and stood short of the goal on seeds 1, 3, 4;
# bench_model_sac_probe on seed 3 at 60k showed its critic overestimating the slow episode two-fold
# (Q 68 against a real discounted return of 27 at 34 km/h; 31.5 for a standstill worth 0). A norm
# bounds how far the critic's values extrapolate to the slow states it has hardly seen
# (docs/learning-runs.md, session 24).
init_alpha: 0.02
critic_layer_norm: true
