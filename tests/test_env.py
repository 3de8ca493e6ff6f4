"""ProstheticGrasp-v1 against the Gymnasium and SB3 contracts, and its argument checks."""

import numpy as np
import pytest
import gymnasium as gym
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from envs import CupParameters

ENV_ID = envs.ENV_ID


@pytest.fixture
def env():
    e = gym.make(ENV_ID)
    yield e
    e.close()


def test_gymnasium_check_env(env):
    gym_check_env(env.unwrapped, skip_render_check=True)


def test_sb3_check_env():
    sb3_check_env(gym.make(ENV_ID, episode_duration_s=0.2), warn=False)


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            obs, _ = env.reset()
            observations.append(obs)
    return np.array(observations), np.array(rewards)


def test_same_seed_gives_identical_long_rollouts():
    actions = np.random.default_rng(0).uniform(-3, 3, size=(500, 1)).astype(np.float32)
    a = rollout(gym.make(ENV_ID, episode_duration_s=1.0), 123, actions)
    b = rollout(gym.make(ENV_ID, episode_duration_s=1.0), 123, actions)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = rollout(gym.make(ENV_ID, episode_duration_s=1.0), 124, actions)
    assert not np.array_equal(a[0][:50], c[0][:50])


def test_reset_does_not_depend_on_earlier_steps():
    actions = np.random.default_rng(1).uniform(-5, 5, size=(60, 1)).astype(np.float32)
    used = gym.make(ENV_ID)
    used.reset(seed=7)
    for a in np.random.default_rng(2).uniform(-10, 10, size=(40, 1)).astype(np.float32):
        used.step(a)  # includes pours, slips, maybe a drop
    fresh = gym.make(ENV_ID)
    obs_used, rew_used = rollout(used, 7, actions)
    obs_fresh, rew_fresh = rollout(fresh, 7, actions)
    np.testing.assert_array_equal(obs_used, obs_fresh)
    np.testing.assert_array_equal(rew_used, rew_fresh)


def test_reward_terms_sum_to_reward_and_info_has_ground_truth(env):
    env.reset(seed=0)
    for _ in range(20):
        _, reward, _, _, info = env.step(np.array([1.0], dtype=np.float32))
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        assert set(terms) == {"reward_hold", "reward_slip", "reward_excess", "reward_smooth", "reward_effort", "reward_drop", "reward_crush"}
        assert reward == pytest.approx(sum(terms.values()))
    for key in ("true_mass_kg", "material", "true_force_n", "grip_force_n", "slip_velocity_m_s", "slip_distance_m", "slip_onset_s", "disturbance_events", "holding_force_n"):
        assert key in info


def test_reward_terms_have_their_documented_values():
    """One step of a 5 N added force on a quiet grasp, each term worked out by hand from the
    class docstring's Rewards table and the default weights (hold 1, effort 0.05, excess 0.25
    beyond 1.4 times the holding force, smooth 0.5 at 0.5 N, slip 1 at 0.1 mm, action bound 10 N)."""
    import math

    quiet = {"impulse_rate_hz": 0, "pour_probability": 0}
    env = gym.make(ENV_ID, **quiet)
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.array([5.0], dtype=np.float32))
    assert not terminated and info["added_force_n"] == 5.0
    assert info["reward_effort"] == pytest.approx(-0.05 * (5.0 / 10.0) ** 2, rel=1e-12)  # -0.0125
    # The first step changes the added force from 0 to 5 N: -0.5 * 5/(5 + 0.5).
    assert info["reward_smooth"] == pytest.approx(-0.5 * 5.0 / 5.5, rel=1e-12)
    assert info["reward_hold"] == 1.0
    assert info["reward_drop"] == 0.0 and info["reward_crush"] == 0.0
    # No knock, no pour: the cup does not slide, and the slip term is nothing.
    assert info["slip_distance_m"] == 0.0 and info["slip_onset_s"] is None
    assert info["reward_slip"] == 0.0
    # The holding force: m g (cos a - mu sin a) / (2 (sin a + mu cos a)) for this cup.
    cup = env.unwrapped.scenario.cup
    a, mu = math.radians(cup.taper_deg), cup.static_friction
    holding = info["true_mass_kg"] * 9.81 * (math.cos(a) - mu * math.sin(a)) / (2 * (math.sin(a) + mu * math.cos(a)))
    assert info["holding_force_n"] == pytest.approx(holding, rel=1e-9)
    # The excess term uses the grip averaged over the step's 10 samples; info's grip_force_n
    # is the last sample's.  The same episode at a 1 ms policy period reports every sample's.
    per_sample = gym.make(ENV_ID, policy_period_ms=1, **quiet)
    per_sample.reset(seed=0)
    grips = [per_sample.step(np.array([5.0], dtype=np.float32))[4]["grip_force_n"] for _ in range(10)]
    assert grips[-1] == pytest.approx(info["grip_force_n"], rel=1e-12)  # the same physics
    grip = float(np.mean(grips))
    assert grip > 1.4 * info["holding_force_n"]  # beyond the free safety band: the term is not zero
    x = (grip - 1.4 * info["holding_force_n"]) / info["holding_force_n"]
    assert info["reward_excess"] == pytest.approx(-0.25 * x / (x + 1.0), rel=1e-9)
    assert reward == pytest.approx(1.0 - 0.0125 - 0.25 * x / (x + 1.0) - 0.5 * 5.0 / 5.5, rel=1e-9)
    # A second step at the same 5 N changes nothing: the smoothness term is 0.
    _, _, _, _, info = env.step(np.array([5.0], dtype=np.float32))
    assert info["reward_smooth"] == 0.0


def test_grip_within_the_safety_band_costs_nothing():
    env = gym.make(ENV_ID, impulse_rate_hz=0, pour_probability=0, safety_band=3.0)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert info["grip_force_n"] < 3.0 * info["holding_force_n"] and info["reward_excess"] == 0.0


def test_exposes_model_data_and_frame_skip(env):
    unwrapped = env.unwrapped
    assert unwrapped.model.opt.timestep == pytest.approx(2e-4)
    assert unwrapped.frame_skip == 5 * 10  # 5 physics steps per 1 ms sample, 10 samples per step
    assert unwrapped.dt == pytest.approx(unwrapped.frame_skip * unwrapped.model.opt.timestep)


def test_one_millisecond_policy_period_and_time_limit():
    e = gym.make(ENV_ID, policy_period_ms=1, fsr_history_ms=8, episode_duration_s=0.05)
    obs, _ = e.reset(seed=0)
    assert obs.shape == (8 + 5,)
    steps = 0
    truncated = terminated = False
    while not (truncated or terminated):
        _, _, terminated, truncated, info = e.step(np.zeros(1, dtype=np.float32))
        steps += 1
    assert steps == 50 and truncated and info["time_s"] == pytest.approx(0.05)


def test_out_of_range_actions_are_clipped(env):
    obs_big = env.reset(seed=3)[0]
    obs_big, *_ = env.step(np.array([1e6], dtype=np.float32))
    other = gym.make(ENV_ID)
    other.reset(seed=3)
    obs_max, *_ = other.step(np.array([10.0], dtype=np.float32))
    np.testing.assert_array_equal(obs_big, obs_max)
    assert obs_big[-1] == pytest.approx(10.0)


def test_an_action_in_multiples_of_the_desired_force_is_that_force_in_newtons():
    relative, absolute = gym.make(ENV_ID, action_unit="desired"), gym.make(ENV_ID)
    assert (relative.action_space.low[0], relative.action_space.high[0]) == (-1.0, 4.0)
    _, info = relative.reset(seed=4)
    absolute.reset(seed=4)
    desired = info["desired_force_n"]
    for a in (0.5, -0.25, 1.5):
        obs_r, reward_r, *_, info_r = relative.step(np.array([a], dtype=np.float32))
        obs_a, reward_a, *_, info_a = absolute.step(np.array([a * desired], dtype=np.float32))
        assert info_r["added_force_n"] == pytest.approx(a * desired, rel=1e-6)
        np.testing.assert_allclose(obs_r, obs_a, rtol=1e-5, atol=1e-6)  # the same grasp
        assert reward_r == pytest.approx(reward_a, rel=1e-5, abs=1e-6)
    _, *_, info_r = relative.step(np.array([100.0], dtype=np.float32))  # 4 x F_d, then the motor's 10 N
    assert info_r["added_force_n"] == pytest.approx(min(4.0 * desired, 10.0), rel=1e-6)
    with pytest.raises(ValueError, match=r"action_unit must be one of \['N', 'desired'\], got 'kg'"):
        gym.make(ENV_ID, action_unit="kg")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_is_a_clear_error(env, bad):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be a finite"):
        env.step(np.array([bad], dtype=np.float32))


def test_wrong_action_shape_is_a_clear_error(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(1,\)"):
        env.step(np.zeros(3, dtype=np.float32))


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"scenario": "moon"}, "scenario"),
        ({"policy_period_ms": 0}, "policy_period_ms"),
        ({"policy_period_ms": 2.5}, "policy_period_ms"),
        ({"fsr_history_ms": 4}, "fsr_history_ms"),
        ({"episode_duration_s": -1.0}, "episode_duration_s"),
        ({"max_added_force_n": 0.0}, "max_added_force_n"),
        ({"impulse_force_range_n": (5.0, 1.0)}, "impulse_force_range_n"),
        ({"impulse_force_range_n": (1.0, 50.0)}, "impulse_force_range_n"),
        ({"pour_probability": 1.5}, "pour_probability"),
        ({"drop_penalty": -1.0}, "drop_penalty"),
        ({"render_mode": "human"}, "render_mode"),
        ({"striker_hit": "middle"}, "striker_hit"),
    ],
)
def test_bad_kwargs_raise_value_error_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize(
    "material,mass,overrides,name",
    [
        ("metal", -0.1, {}, "mass_kg"),
        ("wood", 0.2, {}, "material"),
        ("paper", 0.2, {"stiffness_n_per_m": 0.0}, "stiffness_n_per_m"),
        ("plastic", 0.2, {"rs_b_ratio": 0.3}, "rs_b_ratio"),
        ("plastic", 0.2, {"rs_dc_m": 1e-3}, "rs_dc_m"),
        ("plastic", 0.2, {"roughness_amplitude": 0.5}, "roughness_amplitude"),
        ("plastic", 0.2, {"taper_deg": 45.0}, "taper_deg"),
    ],
)
def test_bad_cup_parameters_raise_value_error_naming_the_parameter(material, mass, overrides, name):
    with pytest.raises(ValueError, match=name):
        CupParameters.from_material(material, mass, **overrides)


def test_giving_up_the_grip_drops_the_cup_and_terminates():
    e = gym.make(ENV_ID, scenario="paper", impulse_rate_hz=0.0, pour_probability=0.0)
    e.reset(seed=0)
    for _ in range(200):
        _, reward, terminated, truncated, info = e.step(np.array([-10.0], dtype=np.float32))
        if terminated or truncated:
            break
    # The steps left's hold reward plus a whole episode's worth:
    # 200 steps * (hold 1 + slip 1 + excess 0.25 + smooth 0.5 + effort 0.05) = 560.
    steps_left = 200 - e.unwrapped._steps_done
    assert terminated and info["dropped"] and info["reward_drop"] == pytest.approx(-(steps_left + 560.0))
    assert info["slip_onset_s"] is not None


def test_squeezing_a_paper_cup_crushes_it_and_terminates():
    e = gym.make(ENV_ID, scenario="paper", impulse_rate_hz=0.0, pour_probability=0.0)
    for seed in range(50):
        e.reset(seed=seed)
        if e.unwrapped.scenario.cup.material == "paper":
            break
    for _ in range(200):
        _, _, terminated, truncated, info = e.step(np.array([10.0], dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated and info["crushed"] and info["reward_crush"] == pytest.approx(-(200 - e.unwrapped._steps_done + 560.0))


def test_pouring_raises_the_mass_in_info():
    e = gym.make(ENV_ID, impulse_rate_hz=0.0, pour_probability=1.0, pour_rate_range_kg_s=(0.2, 0.2), pour_duration_range_s=(0.5, 0.5))
    _, info = e.reset(seed=4)
    mass0 = info["true_mass_kg"]
    for _ in range(150):
        _, _, terminated, truncated, info = e.step(np.array([3.0], dtype=np.float32))
        if terminated or truncated:
            break
    assert info["true_mass_kg"] == pytest.approx(mass0 + 0.1, abs=1e-6)


def test_rgb_array_renders_headless():
    e = gym.make(ENV_ID, render_mode="rgb_array", width=160, height=120)
    e.reset(seed=0)
    frame = e.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8 and frame.std() > 5
    e.close()


@pytest.mark.parametrize("scenario", ["paper", "train", "heldout"])
def test_scenario_sets_hold_the_cup_without_help(scenario):
    e = gym.make(ENV_ID, scenario=scenario, impulse_rate_hz=0.0, pour_probability=0.0, episode_duration_s=0.3)
    for seed in range(5):
        e.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = e.step(np.zeros(1, dtype=np.float32))
            done = terminated or truncated
        assert not info["dropped"] and info["slip_onset_s"] is None


@pytest.mark.parametrize("duration_s", [0.05, 0.2])
def test_each_disturbance_is_reported_once_and_only_if_the_episode_reaches_it(duration_s):
    # 30 ms periods.  In a 50 ms episode every knock and pour is scheduled at 50 ms, the end
    # of the schedule (the second period runs past it): none happens, none may be reported.  In 200 ms
    # those the episode reaches (a drop can end it) are reported once each, in time order.
    env = gym.make(ENV_ID, episode_duration_s=duration_s, policy_period_ms=30, pour_probability=1.0, impulse_rate_hz=50.0)
    reported, scheduled_total = [], 0
    for seed in range(10):
        _, info = env.reset(seed=seed)
        scheduled = info["disturbances"]
        scheduled_total += len(scheduled)
        seen, done, n_samples = [], False, 0  # samples simulated (a drop can end it early)
        while not done:
            _, _, terminated, truncated, info = env.step(np.zeros(1, np.float32))
            seen += info["disturbance_events"]
            n_samples += info["samples"]
            done = terminated or truncated
        starts = [int(e["time_s"] * 1000) if e["kind"] == "impulse" else int(e["start_s"] * 1000) for e in scheduled]
        reach = min(n_samples, len(env.unwrapped._schedule))  # the schedule covers the set duration only
        assert seen == [e for e, k in sorted(zip(scheduled, starts), key=lambda p: p[1]) if k < reach]
        reported += seen
    assert scheduled_total > 20
    if duration_s == 0.05:
        assert reported == []
    else:
        assert len(reported) > scheduled_total / 2


def test_impulse_duration_none_takes_each_cups_calibrated_contact_time():
    calibrated = gym.make(ENV_ID, scenario="paper", impulse_rate_hz=20.0, impulse_duration_s=None)
    fixed = gym.make(ENV_ID, scenario="paper", impulse_rate_hz=20.0)
    materials = set()
    for seed in range(12):
        _, info = calibrated.reset(seed=seed)
        cup = calibrated.unwrapped.scenario.cup
        materials.add(cup.material)
        impulses = [e for e in info["disturbances"] if e["kind"] == "impulse"]
        assert impulses and all(e["duration_s"] == cup.striker_contact_s for e in impulses)
        _, info = fixed.reset(seed=seed)
        assert all(e["duration_s"] == 0.005 for e in info["disturbances"] if e["kind"] == "impulse")
    assert materials == {"metal", "plastic", "paper"}  # so the contact times differ between episodes


def test_each_episode_draws_its_own_wall_roughness_from_its_seed():
    env = gym.make(ENV_ID, scenario="paper")
    env.reset(seed=3)
    first = env.unwrapped.sim._roughness.copy()
    env.reset(seed=4)
    other = env.unwrapped.sim._roughness.copy()
    env.reset(seed=3)
    np.testing.assert_array_equal(env.unwrapped.sim._roughness, first)
    assert not np.array_equal(first, other)
    # Stationary: a few percent about zero, the same spread under every pad.
    assert abs(first.mean()) < 0.01 and 0.02 < first.std() < 0.04


def test_retired_ids_name_their_replacement():
    with pytest.raises(gym.error.Error, match="replaced by prosgrasp/ProstheticGrasp-v1"):
        gym.make("ProstheticGrasp-v0")
    with pytest.raises(gym.error.Error, match="is now namespaced.*gym.make\\('prosgrasp/ProstheticGrasp-v1'\\)"):
        gym.make("ProstheticGrasp-v1")


def test_the_namespaced_id_makes_without_a_prior_import():
    import subprocess
    import sys

    code = "import gymnasium as gym; env = gym.make('envs:prosgrasp/ProstheticGrasp-v1'); print(env.spec.id)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "prosgrasp/ProstheticGrasp-v1", out.stderr


def test_the_docstring_arguments_table_is_the_constructors_keywords_with_their_defaults():
    import ast
    import inspect
    import re

    from envs.prosthetic_grasp_v1 import ProstheticGraspEnv

    documented = {}
    section = ProstheticGraspEnv.__doc__.split("## Arguments")[1].split("##")[0]
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        names = re.findall(r"``(\w+)``", cells[0]) if line.strip().startswith("| ``") else []
        defaults = [cells[1].strip("`")] if len(names) == 1 else cells[1].split(", ") if names else []
        documented.update({n: ast.literal_eval(d) for n, d in zip(names, defaults)})
    signature = {n: p.default for n, p in inspect.signature(ProstheticGraspEnv.__init__).parameters.items() if n != "self"}
    # The two that gym.make passes to the entry point (envs.make_prosthetic_grasp), not the class.
    entry = {n: p.default for n, p in inspect.signature(envs.make_prosthetic_grasp).parameters.items() if n != "kwargs"}
    assert documented == {**signature, **entry}


@pytest.mark.parametrize("bad", ["2.5", True, b"1", 1 + 2j, [[1.0]], {"force": 1.0}, np.array(["1"])])
def test_an_action_must_be_a_real_number_or_a_one_element_real_array(bad):
    e = gym.make(ENV_ID).unwrapped
    e.reset(seed=0)
    with pytest.raises(ValueError, match="action must"):
        e.step(bad)


@pytest.mark.parametrize("good", [2.5, 2, np.float64(2.5), [2.5], np.array([2.5], dtype=np.float64), np.array([2])])
def test_plain_real_actions_are_accepted(good):
    e = gym.make(ENV_ID).unwrapped
    e.reset(seed=0)
    assert e.step(good)[4]["added_force_n"] == float(np.asarray(good).reshape(-1)[0])


@pytest.mark.parametrize("bad", ["false", 0, 1, None])
def test_sensor_noise_takes_only_a_bool(bad):
    with pytest.raises(ValueError, match="sensor_noise must be True or False"):
        gym.make(ENV_ID, sensor_noise=bad)


def test_a_step_after_the_episode_ended_is_an_error_not_another_penalty():
    e = gym.make(ENV_ID, scenario="paper", impulse_rate_hz=0.0, pour_probability=0.0).unwrapped
    with pytest.raises(RuntimeError, match="call reset"):
        e.step(0.0)  # before any reset
    e.reset(seed=0)
    terminated = False
    while not terminated:
        terminated = e.step(-10.0)[2]
    with pytest.raises(RuntimeError, match="episode ended"):
        e.step(0.0)
    timed = gym.make(ENV_ID, episode_duration_s=0.05).unwrapped
    timed.reset(seed=0)
    for _ in range(5):
        timed.step(0.0)
    with pytest.raises(RuntimeError, match="time is up"):
        timed.step(0.0)
