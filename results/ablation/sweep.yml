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
  all:
  - fsr_window
  - weight_fft
  - slip_dwt
  - grip_decline
  true_mass:
  - fsr_window
  - true_mass
baseline_feature_set: fsr_window
algos:
- ppo
- sac
seeds:
- 0
- 1
- 2
- 3
- 4
scenario_sets:
- train
timesteps:
  ppo: 100000
  sac: 12000
hyperparams:
  sac:
    learning_starts: 1000
    train_freq: 2
    gradient_steps: 1
    buffer_size: 20000
env_kwargs: {}
train_eval_freq: 0
checkpoint_freq: 10000
eval_scenarios: heldout
eval_episodes: 50
eval_seed: 1000000
quick:
  seeds:
  - 0
  timesteps:
    ppo: 128
    sac: 120
  hyperparams:
    ppo:
      n_steps: 64
      batch_size: 32
    sac:
      learning_starts: 50
      batch_size: 32
  checkpoint_freq: 64
  eval_episodes: 2
