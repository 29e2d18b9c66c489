# PPO recipe for 2-core CPUs (docs/learning-runs.md): CleanRL / SB3 continuous-control defaults.
rollout_length: 2048
num_epochs: 10
minibatch_size: 64
