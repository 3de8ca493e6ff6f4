name: ablation
feature_sets:
  fsr_window:
  - fsr_window
  +weight_fft:
  - fsr_window
  - weight_fft
  +slip_dwt:
  - fsr_window
  - slip_dwt
  +grip_decline:
  - fsr_window
  - grip_decline
  papers:
  - fsr_window
  - weight_fft
  - slip_dwt
  - grip_decline
  papers+load:
  - fsr_window
  - weight_fft
  - slip_dwt
  - grip_decline
  - load
  papers+load+stiffness:
  - fsr_window
  - weight_fft
  - slip_dwt
  - grip_decline
  - load
  - stiffness
baseline_feature_set: fsr_window
algos:
- ppo
seeds:
- 0
- 1
- 2
- 3
- 4
scenario_sets:
- train,stress
timesteps:
  ppo: 400000
hyperparams: {}
env_kwargs: {}
scenario_env_kwargs: {}
train_eval_freq: 0
checkpoint_freq: 20000
eval_scenarios: heldout
eval_episodes: 100
eval_seed: 1000000
quick:
  seeds:
  - 0
  timesteps:
    ppo: 128
  hyperparams:
    ppo:
      n_steps: 64
      batch_size: 32
  checkpoint_freq: 64
  eval_episodes: 2
