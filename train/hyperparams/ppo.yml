# PPO for prosgrasp/ProstheticGrasp-v1 (rl-baselines3-zoo layout; plain values only).
prosgrasp/ProstheticGrasp-v1:
  n_timesteps: 100000  # rl_zoo3's budget; python -m train takes --timesteps (default 100000)
  n_envs: 2
  # Observations and rewards (by gamma): a lost cup's cost is hundreds of steps' rewards, and
  # unscaled returns let the value loss swamp PPO's clipped gradient (docs/training.md).
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 1000.0}
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
