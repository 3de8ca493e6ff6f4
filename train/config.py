"""A training run's configuration: command-line options over per-algorithm YAML hyperparameters.

Hyperparameters live in ``train/hyperparams/<algo>.yml``, keyed by environment id as in
rl-baselines3-zoo, with plain values only (numbers, strings, lists, mappings; nothing is
``eval``-ed).  ``policy_kwargs.net_arch`` may be a list or a ``{pi: [...], vf: [...]}``
mapping; ``policy_kwargs.activation_fn`` names a ``torch.nn`` class (``ReLU``, ``Tanh``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from envs.scenarios import SCENARIO_SETS
from features.observations import FEATURE_GROUPS, validate_feature_groups

HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")
ALGOS = ("ppo", "sac", "td3")
ENV_ID = "ProstheticGrasp-v0"
# Keys of a hyperparameter file that configure the run rather than the SB3 algorithm.
RUN_KEYS = ("n_envs", "normalize", "n_timesteps")
MAX_SEED = 2**31 - 1  # the evaluation environments' seeds are seed + 10000 and must stay below 2**32


class ConfigError(ValueError):
    """A bad option or file, said in one line."""


@dataclass
class TrainConfig:
    """Everything a run needs; written to the run folder as ``config.yml``."""

    algo: str = "ppo"
    """SB3 algorithm: ppo, sac or td3."""
    features: tuple[str, ...] = ("fsr_window",)
    """feature groups the policy observes (features.FEATURE_GROUPS)."""
    scenarios: str = "train"
    """scenario set to train on (envs.SCENARIO_SETS)."""
    eval_scenarios: str = "val"
    """scenario set of the periodic evaluation that keeps the best model."""
    timesteps: int = 100_000
    """environment steps to train for (policy steps, not physics steps)."""
    seed: int = 0
    """one seed for python, numpy, torch and the environments."""
    n_envs: int = 1
    """parallel environments (DummyVecEnv)."""
    normalize: bool = True
    """normalise observations with VecNormalize (statistics saved with every checkpoint)."""
    eval_freq: int = 10_000
    """evaluate every this many environment steps (0: never)."""
    eval_episodes: int = 10
    """episodes per evaluation."""
    checkpoint_freq: int = 10_000
    """checkpoint every this many environment steps."""
    torch_threads: int = 1
    """torch.set_num_threads; 1 makes a seed reproduce the same model."""
    env_kwargs: dict = field(default_factory=dict)
    """extra keyword arguments of ProstheticGrasp-v0."""
    hyperparams: dict = field(default_factory=dict)
    """SB3 constructor arguments (from the YAML file, then --hyperparams overrides)."""

    def validate(self) -> "TrainConfig":
        if self.algo not in ALGOS:
            raise ConfigError(f"--algo must be one of {', '.join(ALGOS)}, got {self.algo!r}")
        try:
            self.features = validate_feature_groups(self.features)
        except ValueError:
            raise ConfigError(f"--features must be a comma-separated list of {', '.join(FEATURE_GROUPS)}, got {','.join(self.features) or '(empty)'}") from None
        for name in ("scenarios", "eval_scenarios"):
            if getattr(self, name) not in SCENARIO_SETS:
                raise ConfigError(f"--{name.replace('_', '-')} must be one of {', '.join(sorted(SCENARIO_SETS))}, got {getattr(self, name)!r}")
        for name, low in (("timesteps", 1), ("n_envs", 1), ("eval_episodes", 1), ("checkpoint_freq", 1), ("torch_threads", 1), ("eval_freq", 0), ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
        if not isinstance(self.normalize, bool):  # bool("maybe") would be True
            raise ConfigError(f"hyperparams normalize must be true or false, got {self.normalize!r}")
        if self.seed > MAX_SEED:
            # numpy and SB3 take 32-bit seeds, and the environments' seeds run above this one.
            raise ConfigError(f"--seed must be an integer in [0, {MAX_SEED}], got {self.seed}")
        return self

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["features"] = list(self.features)
        return d

    @classmethod
    def from_dict(cls, data: dict) -> "TrainConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"unknown config keys: {', '.join(unknown)}")
        values = dict(data)
        if "features" in values:
            values["features"] = tuple(values["features"])
        return cls(**values)


def read_yaml(path: Path, what: str = ""):
    """The YAML file ``path``, or a one-line ``ConfigError`` naming it (``what`` says what
    kind of file it is)."""
    try:
        return yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read {what}{path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path} is not valid YAML: {str(exc).splitlines()[0]}") from None


def load_hyperparams(algo: str, path: Path | None = None) -> dict:
    """The ``ProstheticGrasp-v0`` entry of ``<algo>.yml`` (or of ``path``)."""
    path = path or HYPERPARAMS_DIR / f"{algo}.yml"
    data = read_yaml(path)
    if not isinstance(data, dict) or ENV_ID not in data or not isinstance(data[ENV_ID], dict):
        raise ConfigError(f"{path} has no mapping for {ENV_ID}")
    return dict(data[ENV_ID])


def build_policy_kwargs(policy_kwargs: dict | None) -> dict:
    """Turn the YAML's plain values into what SB3 takes (an activation name into its class)."""
    import torch

    kwargs = dict(policy_kwargs or {})
    if "activation_fn" in kwargs:
        name = kwargs["activation_fn"]
        cls = getattr(torch.nn, str(name), None)
        if not (isinstance(cls, type) and issubclass(cls, torch.nn.Module)):
            raise ConfigError(f"policy_kwargs.activation_fn must name a torch.nn module (ReLU, Tanh, ...), got {name!r}")
        kwargs["activation_fn"] = cls
    return kwargs


def check_finite_numbers(values: dict, where: str) -> None:
    for key, value in values.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{where}: {key} must be finite, got {value}")
