# Which algorithm and budget train the default policy? (issue 19)
# python -m train.sweep train/sweeps/algorithms.yml --out results/algorithms --workers 2
# The papers' features (the default observation); each algorithm gets about the same
# wall-clock on 2 cores as the default PPO run (7-8 minutes): on-policy PPO steps at about
# 1 k steps/s, the off-policy ones at about 100 steps/s with one gradient step per step.
name: algorithms
feature_sets:
  papers: [fsr_window, weight_fft, slip_dwt, grip_decline]
baseline_feature_set: papers
algos: [ppo, recurrent_ppo, sac, tqc, crossq]
seeds: [0]
scenario_sets: [train]
timesteps:
  ppo: 400000
  recurrent_ppo: 200000
  sac: 40000
  tqc: 40000
  crossq: 40000
checkpoint_freq: 20000
eval_scenarios: heldout
eval_episodes: 200
eval_seed: 1000000
quick:
  timesteps: {ppo: 128, recurrent_ppo: 128, sac: 120, tqc: 120, crossq: 120}
  hyperparams:
    ppo: {n_steps: 64, batch_size: 32}
    recurrent_ppo: {n_steps: 64, batch_size: 32}
    sac: {learning_starts: 50, batch_size: 32}
    tqc: {learning_starts: 50, batch_size: 32}
    crossq: {learning_starts: 50, batch_size: 32}
  checkpoint_freq: 64
  eval_episodes: 2
