"""Feature groups as observations: every combination is a valid env, and each group means what it says."""

import itertools
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs
from features import FEATURE_GROUPS, FeatureObservation


def feature_wrapper(env):
    while not isinstance(env, FeatureObservation):
        env = env.env
    return env

COMBINATIONS = [list(c) for r in range(1, len(FEATURE_GROUPS) + 1) for c in itertools.combinations(FEATURE_GROUPS, r)]


def test_every_feature_combination_has_the_documented_size_and_steps():
    from features.observations import GROUP_SIZES, N_MOTOR

    assert len(COMBINATIONS) == 2 ** len(FEATURE_GROUPS) - 1 == 255
    for groups in COMBINATIONS:
        env = gym.make(envs.ENV_ID, feature_groups=groups, episode_duration_s=0.2)
        size = N_MOTOR + sum(GROUP_SIZES.get(g, 32) for g in groups)  # fsr_window: 32 samples
        obs, _ = env.reset(seed=0)
        assert env.observation_space.shape == obs.shape == (size,), groups
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
        assert obs.shape == (size,) and obs.dtype == np.float32 and np.isfinite(obs).all(), groups


@pytest.mark.parametrize("groups", [[g] for g in FEATURE_GROUPS] + [list(FEATURE_GROUPS)])
def test_each_group_and_all_of_them_pass_check_env(groups):
    # Every combination is the same code filling a different subset of one layout (above).
    env = gym.make(envs.ENV_ID, feature_groups=groups, episode_duration_s=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(feature_wrapper(env), skip_render_check=True)


def test_fsr_window_alone_is_the_raw_observation():
    raw = gym.make(envs.ENV_ID)
    wrapped = gym.make(envs.ENV_ID, feature_groups=["fsr_window"])
    a, _ = raw.reset(seed=2)
    b, _ = wrapped.reset(seed=2)
    np.testing.assert_array_equal(a, b)
    for _ in range(20):
        a, *_ = raw.step(np.array([1.0], dtype=np.float32))
        b, *_ = wrapped.step(np.array([1.0], dtype=np.float32))
        np.testing.assert_array_equal(a, b)


def test_groups_follow_the_documented_layout():
    env = gym.make(envs.ENV_ID, feature_groups="true_mass,slip_dwt,weight_fft,grip_decline", impulse_rate_hz=4.0, pour_probability=0.0)
    obs, _ = env.reset(seed=11)
    assert obs.shape == (5 + 4 + 4 + 1 + 1,)
    saw_slip_flag = saw_estimate = False
    for _ in range(200):
        obs, _, terminated, truncated, info = env.step(np.array([0.0], dtype=np.float32))
        has_estimate, mass, freq, quality = obs[5:9]
        d1sq, d1max, flag, in_event = obs[9:13]
        decline = obs[13]
        assert obs[14] == pytest.approx(info["true_mass_kg"])  # the oracle
        saw_estimate |= has_estimate == 1.0 and mass > 0 and freq > 15 and 0 <= quality <= 1
        if flag == 1.0:
            saw_slip_flag = True
            assert d1max > 0.01 and in_event == 1.0 and decline != 0.0
        if terminated or truncated:
            break
    assert saw_estimate and saw_slip_flag


@pytest.mark.parametrize("groups", [["fsr"], [], ["slip_dwt", "slip_dwt"]])
def test_bad_feature_groups_are_named(groups):
    with pytest.raises(ValueError, match="feature_groups"):
        gym.make(envs.ENV_ID, feature_groups=groups)


def test_features_use_only_the_sensor_stream():
    """Same FSR stream, different ground truth: the non-oracle features do not change.

    Checked once the weight estimate exists (after a knock), so a mass feature that read the
    simulator instead of the stream would show; the oracle, checked alongside, does change."""
    env = gym.make(envs.ENV_ID, feature_groups=["weight_fft", "slip_dwt", "grip_decline", "true_mass"], impulse_rate_hz=3.0)
    obs, _ = env.reset(seed=5)
    assert obs[5] == 0.0  # layout: 5 motor entries, then weight_fft's has-estimate flag
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(np.array([0.0], dtype=np.float32))
        assert not (terminated or truncated)
        if obs[5] == 1.0:
            break
    assert obs[5] == 1.0 and obs[6] > 0  # an estimate (seed 5: after the step at 0.44 s)
    wrapper, base = feature_wrapper(env), env.unwrapped
    raw = base._get_obs()
    before = wrapper.observation(raw)
    np.testing.assert_array_equal(before, obs)  # observation() of the same raw obs is the step's
    cup = base.sim._cup_body
    true_mass = float(base.sim.model.body_mass[cup])
    assert before[-1] == pytest.approx(true_mass)  # the oracle entry
    assert abs(before[6] - true_mass) > 1e-3  # the estimate is not the true mass
    base.sim.model.body_mass[cup] *= 2  # ground truth only
    after = wrapper.observation(raw)
    assert after[-1] == pytest.approx(2 * true_mass)  # the oracle sees it ...
    np.testing.assert_array_equal(before[:-1], after[:-1])  # ... nothing else does


def test_stiffness_is_the_settled_grasps_squeeze_held_for_the_episode():
    from features.stiffness import stiffness_from_settled_grasp

    env = gym.make(envs.ENV_ID, scenario="train", feature_groups=["stiffness"])
    by_material = {}
    for seed in range(12):
        obs, info = env.reset(seed=seed)
        # Motor force (index 1) over thumb travel (index 2, mm), through the pads' geometry.
        k_e = stiffness_from_settled_grasp(obs[1], obs[2], env.unwrapped.equivalent_stiffness_n_per_m, 1.0)
        assert obs[-1] == pytest.approx(np.log10(k_e), rel=1e-6)
        assert obs[-1] == pytest.approx(np.log10(info["stiffness_n_per_m"]), abs=0.05)  # within 12 % of the truth
        for _ in range(5):
            later, *_ = env.step(np.array([2.0], dtype=np.float32))
            assert later[-1] == obs[-1]  # held, though the squeeze changed
        by_material.setdefault(info["material"], []).append(float(obs[-1]))
    # train's cups: paper about 10 kN/m, plastic 38, metal 110 (envs.scenarios)
    assert max(by_material["paper"]) < min(by_material["plastic"]) <= max(by_material["plastic"]) < min(by_material["metal"])
    fixed = gym.make(envs.ENV_ID, feature_groups=["stiffness"], feature_options={"stiffness_n_per_m": 2.0e4})
    assert fixed.reset(seed=0)[0][-1] == pytest.approx(np.log10(2.0e4))
