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
"""

from __future__ import annotations

import math

import numpy as np

FEATURE_GROUPS = ("load",)
DEFAULT_USER_FORCE_SCALE = 0.8  # the gentlest that loses no more train cups than the controller: results/load_ratio_train
# The settled load of the lightest held-out cup is 0.15 N (0.05 kg, about half its weight on
# the thumb); a third of that keeps FSR noise on a near-empty reading from scaling the grip.
DEFAULT_MIN_START_LOAD_N = 0.05
_DESIRED, _LOAD, _LOAD_CHANGE = 0, 5, 6  # entries of the ["load"] observation


class LoadRatioRule:
    """The user's force scaled by the load's growth (see the module docstring).

    user_force_scale: s, the grip over the user's force while the load is unchanged (> 0).
    min_start_load_n: the floor on the settled load L_0 (N, > 0).
    max_added_force_n: the environment's action bound (N, > 0).
    """

    def __init__(self, *, user_force_scale: float = DEFAULT_USER_FORCE_SCALE, min_start_load_n: float = DEFAULT_MIN_START_LOAD_N, max_added_force_n: float = 10.0) -> None:
        for name, value in (("user_force_scale", user_force_scale), ("min_start_load_n", min_start_load_n), ("max_added_force_n", max_added_force_n)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a number > 0, got {value!r}")
        self.user_force_scale = float(user_force_scale)
        self.min_start_load_n = float(min_start_load_n)
        self.max_added_force_n = float(max_added_force_n)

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
        start = np.maximum(load - change, self.min_start_load_n)
        grip = self.user_force_scale * desired * np.maximum(1.0, load / start)
        actions = np.clip(grip - desired, -self.max_added_force_n, self.max_added_force_n).astype(np.float32)[:, None]
        return (actions[0] if obs.ndim == 1 else actions), None
