# SAC's CPU recipe (configs/cpu/sac.yaml: SB3/CleanRL defaults, automatic temperature from
# alpha = 0.02) with the networks' matrix products in bfloat16 (mixed precision: weights, Adam
# states, losses and replay stay float32; model/model_free_util.h, Mlp). Faster only on CPUs with
# bf16 instructions (AVX512_BF16 or AMX); docs/sac-ppo.md "Speed" has the figures. The trial asks
# whether L0 is still met with it (docs/learning-runs.md, session 22).
init_alpha: 0.02
compute_dtype: bfloat16
