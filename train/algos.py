"""The SB3 algorithms a run can use, by name: one table for training and evaluation.

``ppo``, ``sac`` and ``td3`` come from stable-baselines3; ``recurrent_ppo`` (PPO with an
LSTM policy, which remembers a slip a few steps back), ``tqc`` and ``crossq`` from
sb3-contrib.  The classes are imported on first use.
"""

from __future__ import annotations

import importlib

# name: (module, class, default policy)
ALGORITHMS: dict[str, tuple[str, str, str]] = {
    "ppo": ("stable_baselines3", "PPO", "MlpPolicy"),
    "sac": ("stable_baselines3", "SAC", "MlpPolicy"),
    "td3": ("stable_baselines3", "TD3", "MlpPolicy"),
    "recurrent_ppo": ("sb3_contrib", "RecurrentPPO", "MlpLstmPolicy"),
    "tqc": ("sb3_contrib", "TQC", "MlpPolicy"),
    "crossq": ("sb3_contrib", "CrossQ", "MlpPolicy"),
}
ALGOS = tuple(ALGORITHMS)


def algo_class(name: str):
    """The SB3 class of the algorithm ``name`` (one of ``ALGOS``)."""
    if name not in ALGORITHMS:
        raise ValueError(f"algo must be one of {', '.join(ALGOS)}, got {name!r}")
    module, cls, _ = ALGORITHMS[name]
    return getattr(importlib.import_module(module), cls)


def default_policy(name: str) -> str:
    """The policy class name an algorithm's hyperparameter file falls back to."""
    return ALGORITHMS[name][2]
