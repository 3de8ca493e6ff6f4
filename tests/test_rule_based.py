"""The papers' rule-based controller: SB3's predict contract and hand-computed responses."""

import math

import gymnasium as gym
import numpy as np
import pytest

import envs
from agents import RuleBasedController

H, P = 32, 10


def observation(history, desired=1.0):
    return np.concatenate([np.asarray(history, dtype=np.float32), [desired, desired, 0.1, 0.0, 0.0]]).astype(np.float32)


def slip_history(before, after):
    """A flat history whose newest pair steps from ``before`` to ``after``: d1^2 = (after - before)^2 / 2."""
    history = np.full(H, before)
    history[-1] = after
    return history


def test_predict_has_sb3s_signature_and_batches():
    ctrl = RuleBasedController()
    action, state = ctrl.predict(observation(np.full(H, 2.0)))
    assert action.shape == (1,) and action.dtype == np.float32 and state is None and action[0] == 0.0
    # Three environments, each row its own stream: row 0 slips at the second call, row 1
    # stays flat, row 2 slips harder at the third; at the fifth only row 0 starts a new episode.
    flat = observation(np.full(H, 2.0))
    calls = [
        ([flat, flat, flat], [True, True, True]),
        ([observation(slip_history(2.0, 2.3)), flat, flat], [False, False, False]),
        ([observation(np.full(H, 2.3)), flat, observation(slip_history(2.0, 2.5))], [False, False, False]),
        ([observation(np.full(H, 2.3)), flat, observation(np.full(H, 2.5))], [False, False, False]),
        ([flat, flat, observation(np.full(H, 2.5))], [True, False, False]),
        ([observation(slip_history(2.0, 2.3)), flat, observation(np.full(H, 2.5))], [False, False, False]),
    ]
    batched = RuleBasedController()
    alone = [RuleBasedController() for _ in range(3)]  # one controller per row, fed that row only
    got = []
    for rows, starts in calls:
        actions, state = batched.predict(np.stack(rows), episode_start=np.array(starts))
        assert actions.shape == (3, 1) and actions.dtype == np.float32 and state is None
        for i, (row, start) in enumerate(zip(rows, starts)):
            expected, _ = alone[i].predict(row, episode_start=np.array([start]))
            assert actions[i, 0] == expected[0], (len(got), i)
        got.append(actions[:, 0].tolist())
    # By hand (eq. 7, a1 ln(d1^2) + a2): a 0.3 N step is d1^2 = 0.045, 0.5 N is 0.125.
    small, large = 0.3739 * math.log(0.045) + 1.9181, 0.3739 * math.log(0.125) + 1.9181
    expected = [
        [0.0, 0.0, 0.0],
        [small, 0.0, 0.0],
        [small, 0.0, large],
        [small, 0.0, large],
        [0.0, 0.0, large],  # the new episode forgets row 0's reflex; row 2 keeps its own
        [small, 0.0, large],
    ]
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=0)


def test_a_slip_adds_the_decline_of_equation_7():
    ctrl = RuleBasedController()
    ctrl.predict(observation(np.full(H, 2.0)))
    history = np.full(H, 2.0)
    history[-2:] = (2.0, 2.3)  # newest pair: d1^2 = 0.3^2 / 2 = 0.045
    action, _ = ctrl.predict(observation(history))
    expected = 0.3739 * math.log(0.045) + 1.9181  # 0.7587 N
    assert action[0] == pytest.approx(expected, rel=1e-6)
    # The reflex holds after the event.
    action, _ = ctrl.predict(observation(np.full(H, 2.3)))
    assert action[0] == pytest.approx(expected, rel=1e-6)
    # A new episode forgets it.
    action, _ = ctrl.predict(observation(np.full(H, 2.0)), episode_start=np.array([True]))
    assert action[0] == 0.0


def test_reference_force_from_the_weight_estimate():
    mass, k_e, desired = 0.3, 38343.0, 1.0
    f = math.sqrt(2 * k_e / mass) / (2 * math.pi)
    stream = np.full(600, 1.0)
    t = np.arange(400) / 1000.0
    stream[100:500] += 0.4 * np.exp(-0.02 * 2 * math.pi * f * t) * np.sin(2 * math.pi * f * t)  # a knock at sample 100
    ctrl = RuleBasedController(mass_method="fit", slip_threshold=1e6, stiffness_n_per_m=k_e)  # isolate the weight term
    history = np.full(H, 1.0)
    ctrl.predict(observation(history, desired))
    for k in range(0, 600, P):
        history = np.concatenate([history[P:], stream[k : k + P]])
        action, _ = ctrl.predict(observation(history, desired))
    expected = 1.35 * mass * 9.81 / 2.0 - desired  # margin * m g / (2 mu) - F_d
    assert action[0] == pytest.approx(expected, rel=0.01)


def test_on_the_simulator_it_cuts_slip_against_doing_nothing():
    env = gym.make(envs.ENV_ID, scenario="paper", impulse_force_range_n=(0.5, 8.0), episode_duration_s=2.0)
    ctrl = RuleBasedController.for_env(env)
    slid = {"zero": 0.0, "rule": 0.0}
    for name in slid:
        for seed in range(12):
            obs, _ = env.reset(seed=100 + seed)
            ctrl.reset()
            done = False
            while not done:
                action = np.zeros(1, np.float32) if name == "zero" else ctrl.predict(obs)[0]
                obs, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
            slid[name] += info["slip_distance_m"]
    assert slid["rule"] < 0.9 * slid["zero"]  # measured under v1: 0.73 (9.17 vs 12.55 mm)


@pytest.mark.parametrize("kwargs,name", [({"safety_margin": 0.0}, "safety_margin"), ({"policy_period_ms": 64}, "policy_period_ms"), ({"stiffness_n_per_m": -1.0}, "stiffness_n_per_m")])
def test_bad_constants_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        RuleBasedController(**kwargs)
