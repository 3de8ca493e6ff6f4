# The default feature ablation: which engineered features help a grip-force policy?
# python -m train.sweep train/sweeps/ablation.yml --out runs/ablation --workers 2
# Every key is a SweepConfig field (train/sweep.py); --quick applies the `quick` block.
name: ablation
feature_sets:
  fsr_window: [fsr_window]                    # the raw sensor stream alone
  +weight_fft: [fsr_window, weight_fft]       # + the FFT weight estimate (weight paper)
  +slip_dwt: [fsr_window, slip_dwt]           # + the Haar d1^2 slip energy (slip paper)
  +grip_decline: [fsr_window, grip_decline]   # + eq. 7's predicted grip decline
  papers: [fsr_window, weight_fft, slip_dwt, grip_decline]  # all of them: the default observation
  papers+load: [fsr_window, weight_fft, slip_dwt, grip_decline, load]  # + the FSR-read load (features/load.py)
  papers+load+stiffness: [fsr_window, weight_fft, slip_dwt, grip_decline, load, stiffness]  # + k_e: the default policy's
# The knock and slip memory (features/events.py) was screened on one seed (docs/training.md);
# add `+events: [fsr_window, events]` above to sweep it too (5 more trials).
baseline_feature_set: fsr_window
algos: [ppo]
seeds: [0, 1, 2, 3, 4]
scenario_sets: ["train,stress"]               # what the default policy trains on
# The default budget (train.default_job), with the periodic evaluation off (the final model, as
# the default job ships): 35 trials of 5.5-14 minutes each, about 2 h 30 min two at a time on 2
# cores (results/ablation/COMMAND.md). The reward is the environment's default on every set; the
# default job's split (train.default_job.JOBS["default"].env_kwargs) is screened in results/stiffness_screening.
timesteps:
  ppo: 400000
checkpoint_freq: 20000
eval_scenarios: heldout
eval_episodes: 100
eval_seed: 1000000
quick:
  seeds: [0]
  timesteps: {ppo: 128}
  hyperparams:
    ppo: {n_steps: 64, batch_size: 32}
  checkpoint_freq: 64
  eval_episodes: 2
