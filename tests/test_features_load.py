"""The FSR-read load: hand-computed friction, streaming equal to batch, and a pour seen in the group."""

import math

import gymnasium as gym
import numpy as np
import pytest

import envs
from envs.hand_model import FSR_TILT_DEG
from features.load import DEFAULT_FSR_TILT_DEG, LoadTracker, load_trace, wall_friction_n


def test_the_tilt_is_the_hand_models():
    assert DEFAULT_FSR_TILT_DEG == FSR_TILT_DEG


def test_wall_friction_inverts_the_tilted_reading():
    # At 30 deg a squeeze of 2 N and a friction of 0.4 N read 2 cos 30 + 0.4 sin 30 = 1.93205 N.
    assert float(wall_friction_n(2 * math.cos(math.pi / 6) + 0.2, 2.0, fsr_tilt_deg=30.0)) == pytest.approx(0.4)
    assert float(wall_friction_n(1.0, 1.0, fsr_tilt_deg=30.0)) == pytest.approx((1 - math.sqrt(3) / 2) / 0.5)


def test_the_first_block_sets_the_start_and_later_ones_smooth_towards_the_reading():
    tracker = LoadTracker(fs_hz=1000.0, tau_s=0.05, fsr_tilt_deg=30.0)
    assert tracker.change_n == 0.0
    tracker.update_block([2 * math.cos(math.pi / 6) + 0.2] * 10, 2.0)  # f_hat = 0.4 N
    assert tracker.load_n == pytest.approx(0.4) and tracker.change_n == 0.0
    tracker.update_block([2 * math.cos(math.pi / 6) + 0.5] * 20, 2.0)  # f_hat = 1.0 N, 20 samples
    gain = 1 - math.exp(-20 / 50)
    assert tracker.load_n == pytest.approx(0.4 + gain * 0.6)
    assert tracker.change_n == pytest.approx(gain * 0.6)
    tracker.reset()
    assert tracker.start_n is None and tracker.change_n == 0.0


def test_streaming_equals_batch_at_every_block_end():
    rng = np.random.default_rng(3)
    blocks = [rng.normal(2.0, 0.1, int(n)) for n in rng.integers(1, 15, 40)]
    motor = rng.normal(2.0, 0.05, len(blocks))
    load, change = load_trace(blocks, motor, tau_s=0.08)
    tracker = LoadTracker(tau_s=0.08)
    for k, (block, m) in enumerate(zip(blocks, motor)):
        tracker.update_block(list(block), float(m))
        assert tracker.load_n == pytest.approx(load[k], abs=1e-12)
        assert tracker.change_n == pytest.approx(change[k], abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"fsr_tilt_deg": 0.0}, "fsr_tilt_deg"), ({"tau_s": -1.0}, "tau_s"), ({"fs_hz": float("nan")}, "fs_hz")],
)
def test_bad_settings_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LoadTracker(**kwargs)


def test_an_empty_block_is_refused():
    with pytest.raises(ValueError, match="at least one"):
        LoadTracker().update_block([], 1.0)
    with pytest.raises(ValueError, match="differ in length"):
        load_trace([[1.0]], [1.0, 2.0])


def test_a_pour_raises_the_load_by_the_thumbs_share_of_the_added_weight():
    # No knocks, a pour every episode, the user's grasp only: the cup sticks, so the thumb's
    # wall friction grows by about half the poured weight (two sides carry it).
    env = gym.make(envs.ENV_ID, feature_groups="load", impulse_rate_hz=0.0, pour_probability=1.0, sensor_noise=False)
    ratios = []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        start_mass = None
        while True:
            obs, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
            start_mass = info["true_mass_kg"] if start_mass is None else start_mass
            if terminated or truncated:
                break
        if info["dropped"] or info["slip_distance_m"] > 1e-3:
            continue  # a cup that slid is no longer carried by static friction alone
        added_weight_n = (info["true_mass_kg"] - start_mass) * 9.81
        assert obs.shape == (5 + 2,) and obs[-2] > 0  # the motor block, then the load and its change
        ratios.append(obs[-1] / added_weight_n)
    assert ratios, "no pour left the cup sticking"
    assert all(0.3 < r < 0.7 for r in ratios), ratios
