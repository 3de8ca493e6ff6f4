"""The reward ranks what a user cares about: a cup kept scores more than a cup lost.

The bound is worked by hand from the Rewards table; the paired episodes are real ones,
on the same scenario seeds, of policies that keep more or fewer cups.
"""

import gymnasium as gym
import numpy as np
import pytest

from envs import ENV_ID


def test_a_lost_cup_scores_below_the_worst_kept_one_by_hand():
    # 200 steps, costs below their weights: slip 1 + excess 0.25 + smooth 0.5 + effort 0.05 = 1.8;
    # a loss costs a whole episode's worth, 200 * (hold 1 + 1.8) = 560, plus the steps left.
    env = gym.make(ENV_ID).unwrapped
    steps, w = env.episode_steps, 1.8
    assert steps == 200 and env.drop_penalty == pytest.approx(steps * (1.0 + w)) and env.crush_penalty == env.drop_penalty
    worst_kept = steps * (1.0 - w)  # every cost at its bound on every step: -160
    for lost_at in range(1, steps + 1):
        # Best case of a loss at step k: no cost before it, hold reward on the k-1 steps before.
        best_lost = (lost_at - 1) * 1.0 - ((steps - lost_at) * 1.0 + env.drop_penalty)
        assert best_lost < worst_kept  # at k = 200: 199 - 560 = -361 < -160


def _episode(env, seed, act):
    obs, info = env.reset(seed=seed)
    total, done, last = 0.0, False, info
    while not done:
        obs, reward, terminated, truncated, last = env.step(act(obs, last))
        total += reward
        done = terminated or truncated
    return total, bool(last["dropped"] or last["crushed"])


def _margin_policy(margin):
    # A test oracle (it reads the holding force from info, which no real policy sees):
    # grip at ``margin`` times the force that holds the cup's current mass.
    def act(obs, info):
        holding = info.get("holding_force_n")
        if holding is None:
            return np.zeros(1, dtype=np.float32)
        return np.array([margin * holding - info["desired_force_n"]], dtype=np.float32)

    return act


def test_paired_episodes_rank_keeping_the_cup_first():
    """On the same ``stress`` scenarios: the rule-based controller against the zero policy,
    and a grip with the human margin (1.4x the holding force) against one without (1.0x).
    In every pair where one kept the cup and the other lost it, the keeper scored more, and
    the policy that lost more cups has the lower mean return."""
    from agents import RuleBasedController

    env = gym.make(ENV_ID, scenario="stress")
    controller = RuleBasedController.for_env(env)

    def rule_based(obs, info):
        return controller.predict(obs)[0]

    pairs = {"controller vs zero": (rule_based, lambda obs, info: np.zeros(1, dtype=np.float32)), "margin 1.4 vs 1.0": (_margin_policy(1.4), _margin_policy(1.0))}
    for name, (better, worse) in pairs.items():
        results = []
        for seed in range(12):
            controller.reset()
            results.append((_episode(env, seed, better), _episode(env, seed, worse)))
        (returns_a, lost_a), (returns_b, lost_b) = (np.array(x) for x in zip(*[r[0] for r in results])), (np.array(x) for x in zip(*[r[1] for r in results]))
        decided = lost_a != lost_b
        assert decided.any(), f"{name}: no scenario tells the two apart"
        keeper_scored_more = np.where(lost_a[decided], returns_b[decided] > returns_a[decided], returns_a[decided] > returns_b[decided])
        assert keeper_scored_more.all(), name
        assert lost_a.sum() < lost_b.sum() and returns_a.mean() > returns_b.mean(), name
