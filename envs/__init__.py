"""prosgrasp environments: the simulated prosthetic hand and its Gymnasium environment.

``import envs`` registers ``prosgrasp/ProstheticGrasp-v1`` (namespaced, so that no other
package's id can clash with it; ``gym.make("envs:prosgrasp/ProstheticGrasp-v1")`` imports
``envs`` itself); ``envs.simulate_trial`` runs one scripted trial without RL.

The package's names are loaded on first use (PEP 562), so ``import envs`` and
``import envs.cli`` import neither MuJoCo nor numba: the command-line helpers serve
``features``, which runs on recordings without a simulator.
"""

import importlib
import os

# Headless rendering on machines without a display; a user's own choice wins.
os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402

ENV_ID = "prosgrasp/ProstheticGrasp-v1"
_V0_REPLACED = (
    "ProstheticGrasp-v0 was replaced by prosgrasp/ProstheticGrasp-v1, whose friction is rate-and-state with a "
    "random wall roughness instead of v0's periodic wall texture (the slip signal depended on where the pads rested on "
    "it) and whose striker hits the rim; gym.make('prosgrasp/ProstheticGrasp-v1')"
)
RETIRED_IDS = {
    "ProstheticGrasp-v0": _V0_REPLACED,
    "prosgrasp/ProstheticGrasp-v0": _V0_REPLACED,
    "ProstheticGrasp-v1": "ProstheticGrasp-v1 is now namespaced, so that no other package's id can clash with it: "
    "gym.make('prosgrasp/ProstheticGrasp-v1')",
}

# Each lazily exported name and the submodule that defines it.
_LAZY = {
    "MATERIALS": "envs.cups",
    "CupParameters": "envs.cups",
    "HandParameters": "envs.hand_model",
    "HandSimulator": "envs.hand_model",
    "MotorParameters": "envs.hand_model",
    "FSR402": "envs.fsr",
    "FSRParameters": "envs.fsr",
    "PAPER_OBJECTS": "envs.scenarios",
    "SCENARIO_SETS": "envs.scenarios",
    "Scenario": "envs.scenarios",
    "ScenarioSet": "envs.scenarios",
    "TrialRecord": "envs.trial",
    "simulate_trial": "envs.trial",
}


def __getattr__(name: str):
    """``envs.NAME`` for the names in ``_LAZY``: import the submodule on first use and keep
    the value, so later look-ups are plain attribute reads."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


def make_prosthetic_grasp(feature_groups=None, feature_options: dict | None = None, **kwargs) -> gym.Env:
    """Entry point of ``prosgrasp/ProstheticGrasp-v1``: the env inside a ``TimeLimit`` of its own length.

    feature_groups: list of ``features.FEATURE_GROUPS`` (or a comma-separated string) to
        observe instead of the raw observation; None keeps the raw one.
    feature_options: keyword arguments of ``features.FeatureObservation``
        (``stiffness_n_per_m``, ``mass_method``, ``slip_threshold``).
    kwargs: those of ``ProstheticGraspEnv``.

    The episode's step count depends on two kwargs (``episode_duration_s`` and
    ``policy_period_ms``), so the limit is set here rather than fixed at registration.
    """
    from gymnasium.wrappers import TimeLimit

    from envs.prosthetic_grasp_v1 import ProstheticGraspEnv

    env = ProstheticGraspEnv(**kwargs)
    steps = env.episode_steps
    if feature_groups is not None:
        from features.observations import FeatureObservation

        env = FeatureObservation(env, feature_groups, **(feature_options or {}))
    elif feature_options:
        raise ValueError("feature_options needs feature_groups")
    return TimeLimit(env, max_episode_steps=steps)


def retired(env_id: str):
    """Entry point of a retired id: one error that says what replaced it and why."""

    def make(**kwargs):
        raise gym.error.Error(RETIRED_IDS[env_id])

    return make


if ENV_ID not in gym.registry:
    # A string entry point: gym.make imports the simulator, registration does not.
    gym.register(id=ENV_ID, entry_point="envs:make_prosthetic_grasp")
for _retired_id in RETIRED_IDS:
    if _retired_id not in gym.registry:
        gym.register(id=_retired_id, entry_point=retired(_retired_id))

__all__ = sorted(["ENV_ID", "make_prosthetic_grasp", *_LAZY])
