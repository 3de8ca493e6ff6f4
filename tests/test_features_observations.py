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


def test_every_feature_combination_passes_check_env():
    assert len(COMBINATIONS) == 31
    for groups in COMBINATIONS:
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
    """Same FSR stream, different ground truth: the non-oracle features do not change."""
    env = gym.make(envs.ENV_ID, feature_groups=["weight_fft", "slip_dwt", "grip_decline"], impulse_rate_hz=3.0)
    env.reset(seed=5)
    wrapper = feature_wrapper(env)
    before = wrapper.observation(np.zeros(env.unwrapped.fsr_history_ms + 5, dtype=np.float32))
    env.unwrapped.sim.model.body_mass[env.unwrapped.sim._cup_body] *= 2  # ground truth only
    after = wrapper.observation(np.zeros(env.unwrapped.fsr_history_ms + 5, dtype=np.float32))
    np.testing.assert_array_equal(before, after)
