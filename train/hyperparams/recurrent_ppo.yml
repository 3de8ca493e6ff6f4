# RecurrentPPO (sb3-contrib) for prosgrasp/ProstheticGrasp-v1 (rl-baselines3-zoo layout; plain values only).
# PPO's settings with an LSTM of 64 units in front of the same heads.
prosgrasp/ProstheticGrasp-v1:
  n_timesteps: 100000  # rl_zoo3's budget; python -m train takes --timesteps (default 100000)
  n_envs: 2
  normalize: true
  policy: MlpLstmPolicy
  n_steps: 512
  batch_size: 128
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64]
    lstm_hidden_size: 64
