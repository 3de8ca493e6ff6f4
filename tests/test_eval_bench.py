"""``python -m eval.bench --quick`` run for real: every measurement is there and is a number."""

import json
import subprocess
import sys


def test_bench_quick_writes_every_measurement(tmp_path):
    result = subprocess.run([sys.executable, "-m", "eval.bench", "--quick", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "bench.json").read_text())
    for section in ("prosthetic_grasp_default", "prosthetic_grasp_all_features", "inverted_pendulum_v5"):
        r = report[section]
        assert r["env_step_s"] > 0 and r["mj_step_loop_s"] > 0 and r["rollout_s"] > 0
        assert r["frame_skip"] == (50 if section.startswith("prosthetic") else 2)
    assert set(report["ratios"]) == {"env_default_to_bare", "env_all_features_to_bare", "inverted_pendulum_v5_to_bare", "env_heldout_mix_all_features_to_bare", "compiled_physics_to_bare", "feature_layer_share_of_step", "feature_layer_share_by_difference"}
    parts = report["physics_parts"]
    assert parts["substeps"] == 50
    assert all(parts[k] > 0 for k in ("python_mj_step_loop_s", "compiled_mj_step_loop_s", "pad_kernel_s", "compiled_kernel_and_mj_step_s", "step_call_dispatcher_s", "step_call_entry_point_s"))
    assert all(report["training"][k] > 0 for k in ("ppo_train_steps_per_s", "sac_train_steps_per_s", "ppo_peak_rss_mb"))
    assert report["vector_envs"]["dummy_2_env_steps_per_s"] > 0
    assert report["evaluation"]["rule_based_episodes_per_s_serial"] > 0 and report["evaluation"]["batch_speedup"] > 0
    assert "ratio env_default_to_bare" in result.stdout


def test_bare_loop_steps_the_states_the_env_visits():
    """InvertedPendulum-v5 resets when the pole passes 0.2 rad: the recorded states are the
    env's own (stepping one with bare mj_step gives the next, except across a reset) and
    never the fallen pole a free-running bare loop would reach."""
    import gymnasium as gym
    import mujoco
    import numpy as np

    from eval.bench import bare_loops, visited_states

    env = gym.make("InvertedPendulum-v5")
    base = env.unwrapped
    states = visited_states(env, np.zeros(1, dtype=np.float32), 300, seed=0)
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    scratch, after = mujoco.MjData(base.model), np.empty(states.shape[1])
    replayed = resets = 0
    for k in range(len(states) - 1):
        mujoco.mj_setState(base.model, scratch, states[k], spec)
        for _ in range(base.frame_skip):
            mujoco.mj_step(base.model, scratch)
        mujoco.mj_getState(base.model, scratch, after, spec)
        if np.array_equal(after, states[k + 1]):
            replayed += 1
        else:
            resets += 1
            assert states[k + 1][0] == 0.0  # time restarts: the env reset there
    assert resets >= 3 and replayed + resets == len(states) - 1
    angle = states[:, 1 + base.model.jnt_qposadr[1]]  # qpos follows time in the state vector
    assert np.abs(angle).max() < 0.3
    timing = bare_loops(base.model, states, base.frame_skip)
    assert timing["mj_step_loop_s"] > 0 and timing["rollout_s"] > 0
