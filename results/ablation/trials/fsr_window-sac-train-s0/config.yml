algo: sac
features:
- fsr_window
scenarios: train
eval_scenarios: val
timesteps: 12000
seed: 0
n_envs: 1
normalize: true
eval_freq: 0
eval_episodes: 10
checkpoint_freq: 10000
torch_threads: 1
env_kwargs: {}
hyperparams:
  policy: MlpPolicy
  learning_starts: 1000
  buffer_size: 20000
  batch_size: 256
  gamma: 0.98
  tau: 0.02
  train_freq: 2
  gradient_steps: 1
  learning_rate: 0.0003
  policy_kwargs:
    net_arch:
    - 128
    - 128
