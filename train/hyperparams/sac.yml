# SAC for prosgrasp/ProstheticGrasp-v1 (rl-baselines3-zoo layout; plain values only).
prosgrasp/ProstheticGrasp-v1:
  n_timesteps: 100000  # rl_zoo3's budget; python -m train takes --timesteps (default 100000)
  n_envs: 1
  normalize: true
  policy: MlpPolicy
  learning_starts: 1000
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_rate: 0.0003
  policy_kwargs:
    net_arch: [128, 128]
