# SAC's CPU recipe (configs/cpu/sac.yaml) with gamma 0.95 (a 20-step, 2 s horizon) instead of 0.99.
# gamma 0.98 (trials/sac_g098.yaml) held L0 on three of five seeds where the recipe held one of four
# on session 24's host; with the reward proportional to progress, a short horizon makes a state's
# value nearly its speed, so the critic's preference for the throttle is large against its errors
# (docs/learning-runs.md, session 24). The +10 of arriving is worth 0.95^80 = 0.02 of itself from
# the start of an 80-step route: this trial asks about L0, not about the traffic rungs.
init_alpha: 0.02
gamma: 0.95
