# The default feature ablation: which engineered features help a grip-force policy?
# python -m train.sweep train/sweeps/ablation.yml --out results/ablation
# Every key is a SweepConfig field (train/sweep.py); --quick applies the `quick` block.
name: ablation
feature_sets:
  fsr_window: [fsr_window]                    # the raw sensor stream alone
  +weight_fft: [fsr_window, weight_fft]       # + the FFT weight estimate (weight paper)
  +slip_dwt: [fsr_window, slip_dwt]           # + the Haar d1^2 slip energy (slip paper)
  +grip_decline: [fsr_window, grip_decline]   # + eq. 7's predicted grip decline
  all: [fsr_window, weight_fft, slip_dwt, grip_decline]
  true_mass: [fsr_window, true_mass]          # oracle: the true mass, an upper reference
baseline_feature_set: fsr_window
algos: [ppo, sac]
seeds: [0, 1, 2, 3, 4]
scenario_sets: [train]
# A modest budget (about an hour for the 60 trials on 2 cores): PPO at ~1 k steps/s,
# SAC at ~100 steps/s with one gradient step every second environment step.
timesteps:
  ppo: 100000
  sac: 12000
hyperparams:
  sac:
    learning_starts: 1000
    train_freq: 2
    gradient_steps: 1
    buffer_size: 20000  # the whole run fits; keeps each checkpoint's replay buffer small
checkpoint_freq: 10000
eval_scenarios: heldout
eval_episodes: 50
eval_seed: 1000000
quick:
  seeds: [0]
  timesteps: {ppo: 128, sac: 120}
  hyperparams:
    ppo: {n_steps: 64, batch_size: 32}
    sac: {learning_starts: 50, batch_size: 32}
  checkpoint_freq: 64
  eval_episodes: 2
