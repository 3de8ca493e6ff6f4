"""A grip that follows the FSR-read load: the user's force, scaled as the load grows.

The model.  While the cup sticks, the least grip that holds it is proportional to the load
the pads carry, its weight and the liquid poured into it: $H(t) = W(t)/(2\\mu)$ for two
contacts of friction $\\mu$.  The ``load`` feature (``features.load``) is the wall's friction
on the thumb read off the tilted FSR, the thumb's share of that load, so
$H(t)/H(0) \\approx L(t)/L_0$ with $L_0$ the settled grasp's.  Neither $\\mu$ nor $W$ has to
be known.  The user's force $F_d$ holds the settled cup with $r = F_d/H(0)$ times its
holding force (1.3-2 in every scenario set, ``envs.scenarios``).  The rule asks for

    F = s * F_d * max(1, L / max(L_0, min_start_load_n))

so the grip keeps the margin $s\\,r$ as a pour fills the cup, and $s < 1$ gives up the top
of the user's margin for a gentler grip.  The action is the added force $F - F_d$ (N),
clipped to ``[-max_added_force_n, max_added_force_n]``.  Unlike ``eval.experiments.margin_oracle``
it is told nothing: it reads the observation alone, so a real hand could run it.  It has no
slip reflex and no memory of knocks.

It reads the observation of ``feature_groups=["load"]`` (``FEATURE_GROUPS``): the motor
block (desired force first) and the load group's two entries, $L$ and $L - L_0$.

A learnt policy can act on top of it (``python -m train --base-policy load-ratio``), with the rule
at $s = 1$: the user's own force, following the load.  The policy's action $a \\in [-10, 10]$
scales that grip to $(1 + a/10)\\,F$, so $a = 0$ keeps the user's margin through a pour, $a = -2$
is the rule at its default $s = 0.8$, $-10$ asks for the least command and $+10$ for twice the
user's force.  ``OnLoadRatio`` does that for training, and its ``command`` is the same for a
policy that is evaluated (``with_base_policy`` wraps an environment by ``--base-policy``'s
name).  The scale keeps what the policy learns proportional to the cup's load, as the rule is.

Soft walls.  A paper cup is lost where a metal or plastic one of the same holding force is kept:
a knock loads the pads by the striker's force, and a paper wall buckles at 8 N, more often under
a knock when it is held loosely (``eval.experiments.margin_classes`` measures how much more grip
the paper cups need).
``soft_wall_scale`` multiplies the grip where the ``stiffness`` feature reads a wall softer than
``SOFT_WALL_STIFFNESS_N_PER_M``:

    F = s * F_d * max(1, L / max(L_0, min_start_load_n)) * (g if k_e < k_soft else 1)

``--base-policy load-ratio-soft-walls`` puts a policy on top of the rule at s = 0.8 and g = 2
(``BASE_POLICY_RULES``): the user's force less a fifth on metal and plastic cups, and 1.6 times
it on paper ones.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from features.observations import entry_index

FEATURE_GROUPS = ("load",)
DEFAULT_USER_FORCE_SCALE = 0.8  # the gentlest that loses no more train cups than the controller: results/load_ratio_train
# The settled load of the lightest held-out cup is 0.15 N (0.05 kg, about half its weight on
# the thumb); a third of that keeps FSR noise on a near-empty reading from scaling the grip.
DEFAULT_MIN_START_LOAD_N = 0.05
# Entries of the ["load"] observation (no FSR window: the history length does not matter).
_DESIRED, _LOAD = entry_index(FEATURE_GROUPS, 0, "motor"), entry_index(FEATURE_GROUPS, 0, "load")
_LOAD_CHANGE = _LOAD + 1
SCALE_ACTION_BOUND = 10.0  # a in [-10, 10] asks for (1 + a/10) times the rule's grip
BASE_USER_FORCE_SCALE = 1.0  # under a learnt policy the rule is the user's force following the load
# Between paper and plastic walls: Table I gives k_e = 9.7 kN/m for paper and 38 kN/m for plastic,
# and no scenario set scales them by more than 0.5-1.3, so every paper cup lies below and every
# plastic or metal one above (envs.cups.MATERIALS, envs.scenarios).
SOFT_WALL_STIFFNESS_N_PER_M = 16_000.0
_LOG10_SOFT_WALL = math.log10(SOFT_WALL_STIFFNESS_N_PER_M)  # the stiffness feature is log10(k_e)
# python -m train --base-policy NAME: the rule a policy acts on top of (train.config.BASE_POLICIES
# lists the same names and "none").
BASE_POLICY_RULES = {
    "load-ratio": {"user_force_scale": BASE_USER_FORCE_SCALE},
    # The rule at its gentle scale on metal and plastic, and twice that on paper, whose cups need
    # about twice the margin of heavy metal and plastic ones (docs/training.md, "What each class
    # of cup needs").
    "load-ratio-soft-walls": {"user_force_scale": 0.8, "soft_wall_scale": 2.0},
}


class LoadRatioRule:
    """The user's force scaled by the load's growth (see the module docstring).

    user_force_scale: s, the grip over the user's force while the load is unchanged (> 0).
    min_start_load_n: the floor on the settled load L_0 (N, > 0).
    max_added_force_n: the environment's action bound (N, > 0).
    soft_wall_scale: g, the grip's factor on a wall softer than ``SOFT_WALL_STIFFNESS_N_PER_M``
        (> 0; 1 reads no stiffness, otherwise ``grip_n`` needs it).
    """

    def __init__(self, *, user_force_scale: float = DEFAULT_USER_FORCE_SCALE, min_start_load_n: float = DEFAULT_MIN_START_LOAD_N, max_added_force_n: float = 10.0, soft_wall_scale: float = 1.0) -> None:
        values = (("user_force_scale", user_force_scale), ("min_start_load_n", min_start_load_n), ("max_added_force_n", max_added_force_n), ("soft_wall_scale", soft_wall_scale))
        for name, value in values:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a number > 0, got {value!r}")
        self.user_force_scale = float(user_force_scale)
        self.min_start_load_n = float(min_start_load_n)
        self.max_added_force_n = float(max_added_force_n)
        self.soft_wall_scale = float(soft_wall_scale)

    @classmethod
    def for_env(cls, env, **kwargs) -> "LoadRatioRule":
        """A rule matched to ``env``'s action bound (``env`` must observe ``FEATURE_GROUPS``)."""
        base = env.unwrapped
        if getattr(base, "action_unit", "N") != "N":
            raise ValueError(f"the load-ratio rule commands newtons: make its environment with action_unit='N', got {base.action_unit!r}")
        return cls(max_added_force_n=base.max_added_force_n, **kwargs)

    def reset(self) -> None:
        """Nothing to forget: the load tracker lives in the observation wrapper."""

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3's signature: returns ``(actions, state)``; ``state`` is unused and returned as None."""
        obs = np.asarray(observation, dtype=np.float64)
        batch = obs[None, :] if obs.ndim == 1 else obs
        if batch.shape[1] != _LOAD_CHANGE + 1:
            raise ValueError(f"observation has {batch.shape[1]} entries; the load-ratio rule reads the {_LOAD_CHANGE + 1} of feature_groups={list(FEATURE_GROUPS)}")
        desired, load, change = batch[:, _DESIRED], batch[:, _LOAD], batch[:, _LOAD_CHANGE]
        actions = self._added(self.grip_n(desired, load, change), desired)[:, None]
        return (actions[0] if obs.ndim == 1 else actions), None

    def grip_n(self, desired, load, change, log10_stiffness=None):
        """The grip the rule asks for (N), from the desired force, L and L - L_0 (N), and with a
        ``soft_wall_scale`` the stiffness feature (log10 of k_e in N/m)."""
        start = np.maximum(np.asarray(load) - np.asarray(change), self.min_start_load_n)
        grip = self.user_force_scale * np.asarray(desired) * np.maximum(1.0, np.asarray(load) / start)
        if self.soft_wall_scale == 1.0:
            return grip
        if log10_stiffness is None:
            raise ValueError("a soft_wall_scale reads the stiffness feature: pass log10_stiffness")
        return grip * np.where(np.asarray(log10_stiffness) < _LOG10_SOFT_WALL, self.soft_wall_scale, 1.0)

    def scale_grip(self, action, grip_n, desired):
        """The added force (N) of a policy's ``action`` on top of the rule's ``grip_n``:
        ``(1 + a/10)`` times it, ``a`` clipped to [-10, 10], less the desired force, within the bound."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -SCALE_ACTION_BOUND, SCALE_ACTION_BOUND)
        return self._added((1.0 + a / SCALE_ACTION_BOUND) * grip_n, desired)

    def _added(self, grip, desired):
        return np.clip(grip - desired, -self.max_added_force_n, self.max_added_force_n).astype(np.float32)


class OnLoadRatio(gym.Wrapper):
    """The environment with its action as a scale on the load-ratio rule's grip (module docstring).

    The wrapped environment must observe the ``load`` group (``gym.make(..., feature_groups=...)``).
    Its action space becomes ``Box(-10, 10, (1,))``; ``info["base_grip_n"]`` is the rule's grip of
    the step.  rule: the ``LoadRatioRule`` (default: ``BASE_USER_FORCE_SCALE``, matched to the
    environment's action bound); a rule with a ``soft_wall_scale`` needs the ``stiffness`` group too.
    """

    def __init__(self, env: gym.Env, rule: LoadRatioRule | None = None) -> None:
        super().__init__(env)
        groups = env.get_wrapper_attr("feature_groups")
        self.rule = rule or LoadRatioRule.for_env(env, user_force_scale=BASE_USER_FORCE_SCALE)
        needed = ["load"] + (["stiffness"] if self.rule.soft_wall_scale != 1.0 else [])
        missing = [g for g in needed if g not in groups]
        if missing:
            raise ValueError(f"the base policy reads the {' and '.join(missing)} group: observe it (feature_groups={list(groups) + missing})")
        history = int(env.unwrapped.fsr_history_ms)
        # Where the rule's inputs lie, once: the layout is fixed for the wrapper's life.
        self._desired_at, self._load_at = entry_index(groups, history, "motor"), entry_index(groups, history, "load")
        self._stiffness_at = entry_index(groups, history, "stiffness") if "stiffness" in needed else None
        self.action_space = spaces.Box(-SCALE_ACTION_BOUND, SCALE_ACTION_BOUND, (1,), np.float32)
        self._obs = None

    def reset(self, **kwargs):
        self._obs, info = self.env.reset(**kwargs)
        return self._obs, info

    def command(self, action, observation):
        """``(added force, rule's grip)`` (N) for the policy's ``action`` after ``observation``
        (the raw one, as this environment returns it)."""
        obs = np.asarray(observation, dtype=np.float64)
        desired, load = obs[self._desired_at], obs[self._load_at]
        stiffness = None if self._stiffness_at is None else obs[self._stiffness_at]
        grip = self.rule.grip_n(desired, load, obs[self._load_at + 1], stiffness)
        return self.rule.scale_grip(action, grip, desired), float(grip)

    def step(self, action):
        added, grip = self.command(action, self._obs)
        self._obs, reward, terminated, truncated, info = self.env.step(added)
        info["base_grip_n"] = grip
        return self._obs, reward, terminated, truncated, info


def with_base_policy(env: gym.Env, base_policy: str) -> gym.Env:
    """``env`` as a ``python -m train --base-policy`` run acts in it: ``OnLoadRatio`` around it
    with the rule of ``BASE_POLICY_RULES[base_policy]``, itself for ``"none"``."""
    if base_policy == "none":
        return env
    return OnLoadRatio(env, LoadRatioRule.for_env(env, **BASE_POLICY_RULES[base_policy]))
