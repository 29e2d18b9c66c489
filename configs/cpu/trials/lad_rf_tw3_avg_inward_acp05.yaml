# trials/lad_rf_tw3_avg_inward.yaml (REINFORCE, terminal_weight 3, the averaged actor evaluated, the
# anti-windup clamp) with CAPS's temporal term (action_change_penalty 0.5, as trials/lad_candidate_acp05.yaml
# added it to the recipe in session 20). Session 23: the inward trial replays the REINFORCE trial on L0
# evaluation for evaluation to 35k, its two lost evaluations included (s1 75 % at 27.6k, s2 0 % at 35.1k,
# a steering swing that grows where the route advances to its last road, session 21). The penalty made
# the recipe's steering 3x smoother in session 20. Does it hold the swing down while keeping the
# REINFORCE trial's early driving (>= 90 % at 10.3k)?
deter: 128
hidden: 64
units: 64
batch: 8
length: 32
train_ratio: 64
actor_grad: reinforce
actor_max_std: 0.3
critic_context: true
explore_hold_steps: 5000
explore_hold_length: 20
obs_norm: true
obs_norm_steps: 5000
optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.3}
gamma: 0.99
terminal_weight: 3
actor_average_rate: 0.002
evaluated_actor: averaged
action_change_penalty: 0.5
lidar_ad:
  rawm:
    max_residual: 0.5
    eps: 0.02
    clamp_gradient: inward
  dlir:
    detach_embedding: true
  arc:
    horizon: 10  # the default K, written out so that the K sweep's K10 is Table III's training
