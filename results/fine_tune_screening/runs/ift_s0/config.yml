algo: ppo
features:
- fsr_window
- weight_fft
- slip_dwt
- grip_decline
- load
- stiffness
base_policy: none
scenarios: train,stress
eval_scenarios: val
timesteps: 200000
seed: 0
n_envs: 2
normalize:
  norm_obs: true
  norm_reward: true
  clip_reward: 1000.0
eval_freq: 0
eval_episodes: 10
checkpoint_freq: 10000
torch_threads: 1
init_from: agents/pretrained/ppo_default
env_kwargs:
  excess_force_weight: 1.0
scenario_env_kwargs:
  stress:
    excess_force_weight: 0.05
hyperparams:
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
    net_arch:
    - 64
    - 64
