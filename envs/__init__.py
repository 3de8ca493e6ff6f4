"""prosgrasp environments: the simulated prosthetic hand and its Gymnasium environment.

``import envs`` registers ``ProstheticGrasp-v0``; ``envs.simulate_trial`` runs one scripted
trial without RL.
"""

import os

# Headless rendering on machines without a display; a user's own choice wins.
os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
from gymnasium.wrappers import TimeLimit  # noqa: E402

from envs.hand_model import MATERIALS, CupParameters, HandSimulator, MotorParameters  # noqa: E402
from envs.fsr import FSR402, FSRParameters  # noqa: E402
from envs.scenarios import PAPER_OBJECTS, SCENARIO_SETS, Scenario, ScenarioSet  # noqa: E402
from envs.trial import TrialRecord, simulate_trial  # noqa: E402

ENV_ID = "ProstheticGrasp-v0"


def make_prosthetic_grasp(feature_groups=None, feature_options: dict | None = None, **kwargs) -> gym.Env:
    """Entry point of ``ProstheticGrasp-v0``: the env inside a ``TimeLimit`` of its own length.

    feature_groups: list of ``features.FEATURE_GROUPS`` (or a comma-separated string) to
        observe instead of the raw observation; None keeps the raw one.
    feature_options: keyword arguments of ``features.FeatureObservation``
        (``stiffness_n_per_m``, ``mass_method``, ``slip_threshold``).
    kwargs: those of ``ProstheticGraspEnv``.

    The episode's step count depends on two kwargs (``episode_duration_s`` and
    ``policy_period_ms``), so the limit is set here rather than fixed at registration.
    """
    from envs.prosthetic_grasp_v0 import ProstheticGraspEnv

    env = ProstheticGraspEnv(**kwargs)
    steps = int(round(env.episode_duration_s / env.dt))
    if feature_groups is not None:
        from features.observations import FeatureObservation

        env = FeatureObservation(env, feature_groups, **(feature_options or {}))
    elif feature_options:
        raise ValueError("feature_options needs feature_groups")
    return TimeLimit(env, max_episode_steps=steps)


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="envs:make_prosthetic_grasp")

__all__ = [
    "ENV_ID",
    "MATERIALS",
    "PAPER_OBJECTS",
    "SCENARIO_SETS",
    "CupParameters",
    "FSR402",
    "FSRParameters",
    "HandSimulator",
    "MotorParameters",
    "Scenario",
    "ScenarioSet",
    "TrialRecord",
    "make_prosthetic_grasp",
    "simulate_trial",
]
