"""The compiled sample path (numba calling MuJoCo's C mj_step) equals the Python-bindings path."""

import numpy as np
import pytest

from envs import CupParameters, HandSimulator
from envs import interface


@pytest.mark.skipif(not interface.HAVE_COMPILED_SAMPLE, reason="MuJoCo's shared library was not found")
@pytest.mark.parametrize("material,mass,grasp,knock", [("metal", 0.42, 1.0, 4.0), ("paper", 0.105, 0.5, 2.0)])
def test_compiled_and_python_stepping_agree_exactly(material, mass, grasp, knock):
    traces = []
    for compiled in (True, False):
        sim = HandSimulator(compiled_sample=compiled)
        assert sim.compiled_sample == compiled
        sim.configure(CupParameters.from_material(material, mass))
        sim.grasp(grasp)
        rows = []
        for k in range(400):
            sim.step(grasp, knock if 200 <= k < 205 else 0.0, pour_rate_kg_s=0.1 if k > 300 else 0.0)
            rows.append((sim.true_force_n, sim.grip_force_n, sim.normal_force_n, sim.slid_m, sim.drop_m, sim.max_pad_normal_force_n, sim.thumb_position_m))
        traces.append(np.array(rows))
    np.testing.assert_array_equal(traces[0], traces[1])
    assert traces[0][:, 3].max() > 0  # the knock made it slide: the comparison covers sliding


@pytest.mark.skipif(not interface.HAVE_COMPILED_SAMPLE, reason="MuJoCo's shared library was not found")
def test_compiled_policy_period_equals_the_python_sample_loop():
    """The environment's whole-period compiled loop (interface.advance_period) against the
    per-sample Python loop, through knocks, pours (Python samples inside a compiled period),
    noise-block refills and drops."""
    import gymnasium as gym

    import envs

    harsh = dict(impulse_rate_hz=6.0, impulse_force_range_n=(2.0, 15.0), pour_probability=1.0, episode_duration_s=3.0)
    calm = dict(impulse_rate_hz=1.0, impulse_force_range_n=(0.5, 3.0), pour_probability=1.0, episode_duration_s=5.0)
    runs = []
    for compiled in (True, False):
        rows, drops, pours = [], 0, 0
        for kwargs, actions in ((harsh, (-3.0, 1.0)), (calm, (0.0, 2.0))):
            env = gym.make(envs.ENV_ID, **kwargs)
            env.unwrapped.sim.compiled_sample = compiled
            rng = np.random.default_rng(5)
            for episode in range(3):
                obs, info = env.reset(seed=100 + episode)
                pours += any(e["kind"] == "pour" for e in info["disturbances"])
                done = False
                while not done:
                    obs, reward, terminated, truncated, info = env.step(rng.uniform(*actions, 1).astype(np.float32))
                    rows.append(np.concatenate([obs, [reward, info["true_force_n"], info["grip_force_n"], info["slip_distance_m"], info["samples"], len(info["slip_onsets_s"]), info["time_s"]]]))
                    done = terminated or truncated
                drops += bool(info["dropped"])
            env.close()
        runs.append(np.array(rows))
    np.testing.assert_array_equal(runs[0], runs[1])
    # Drops end periods early; 5 s episodes cross a 4096-sample noise block.
    assert drops >= 1 and pours == 6 and runs[0][:, -1].max() > 4.1


def test_without_the_jit_the_python_path_runs_the_physics():
    """With NUMBA_DISABLE_JIT=1 the symbol-bound mj_step would be a no-op from Python, so the
    simulator must take the Python-bindings path and still move."""
    import os
    import subprocess
    import sys

    code = (
        "from envs import interface, CupParameters, HandSimulator\n"
        "assert not interface.HAVE_COMPILED_SAMPLE\n"
        "sim = HandSimulator(); sim.configure(CupParameters.from_material('plastic', 0.235)); sim.grasp(2.0)\n"
        "t0 = float(sim.data.time); sim.step(2.0, 0.0)\n"
        "assert float(sim.data.time) > t0 and sim.motor_force_n > 0, (sim.data.time, sim.motor_force_n)\n"
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
