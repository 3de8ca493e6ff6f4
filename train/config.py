"""A training run's configuration: command-line options over per-algorithm YAML hyperparameters.

Hyperparameters live in ``train/hyperparams/<algo>.yml``, keyed by environment id as in
rl-baselines3-zoo, with plain values only (numbers, strings, lists, mappings; nothing is
``eval``-ed).  ``policy_kwargs.net_arch`` may be a list or a ``{pi: [...], vf: [...]}``
mapping; ``policy_kwargs.activation_fn`` names a ``torch.nn`` class (``ReLU``, ``Tanh``).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from envs import ENV_ID
from envs.scenarios import SCENARIO_SETS
from features.observations import DEFAULT_FEATURE_GROUPS, FEATURE_GROUPS, validate_feature_groups

from train.algos import ALGOS

HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")
# Keys of a hyperparameter file that configure the run rather than the SB3 algorithm.
RUN_KEYS = ("n_envs", "normalize", "n_timesteps")
MAX_SEED = 2**31 - 1  # the evaluation environments' seeds are seed + 10000 and must stay below 2**32


class ConfigError(ValueError):
    """A bad option or file, said in one line."""


def setting(default, help: str, *, unit: str = "", option: bool = True, from_hyperparams: bool = False):
    """A ``TrainConfig`` field declared once: its default and its line of ``--help``.

    unit: what the default counts (``steps``), shown after it in ``--help``.
    option: the field has a ``python -m train --option`` of its name (``n_envs`` is
        ``--n-envs``); the others come from the hyperparameter file or another command.
    from_hyperparams: without its option, the field takes the hyperparameter file's key of
        its name, else the default.
    """
    metadata = {"help": help, "unit": unit, "option": option, "from_hyperparams": from_hyperparams}
    if isinstance(default, (dict, list)):
        return field(default_factory=lambda: copy.deepcopy(default), metadata=metadata)
    return field(default=default, metadata=metadata)


@dataclass
class TrainConfig:
    """Everything a run needs; written to the run folder as ``config.yml``.

    Each field's ``setting`` is also its ``python -m train`` option: a tuple is a
    comma-separated list there, an int an integer; ``validate`` checks the values.
    """

    algo: str = setting("ppo", f"SB3 algorithm: {', '.join(ALGOS)}")
    features: tuple[str, ...] = setting(DEFAULT_FEATURE_GROUPS, f"comma-separated feature groups the policy observes: {', '.join(FEATURE_GROUPS)}")
    scenarios: str = setting("train", f"scenario set to train on: {', '.join(sorted(SCENARIO_SETS))}; comma-separated sets are dealt to the training environments in turn (n_envs at least their number)")
    eval_scenarios: str = setting("val", "scenario set of the periodic evaluation that keeps the best model")
    timesteps: int = setting(100_000, "environment steps to train for (policy steps, not physics steps; PPO trains whole rollouts of n_steps x n_envs, so it may run past this)", unit="steps")
    seed: int = setting(0, "one seed for python, numpy, torch and the environments")
    n_envs: int = setting(1, "parallel environments (DummyVecEnv)", from_hyperparams=True)
    normalize: bool = setting(True, "normalise observations with VecNormalize (statistics saved with every checkpoint)", option=False, from_hyperparams=True)
    eval_freq: int = setting(10_000, "evaluate every this many environment steps (0: never)", unit="steps")
    eval_episodes: int = setting(10, "episodes per evaluation", unit="episodes")
    checkpoint_freq: int = setting(10_000, "checkpoint every this many environment steps", unit="steps")
    torch_threads: int = setting(1, "torch threads (torch.set_num_threads); 1 makes a seed reproduce the same model")
    env_kwargs: dict = setting({}, f"extra keyword arguments of {ENV_ID}", option=False)
    hyperparams: dict = setting({}, f"SB3 constructor arguments: the hyperparameter file's (less {', '.join(RUN_KEYS)}), then --hyperparams overrides", option=False)

    def validate(self) -> "TrainConfig":
        if self.algo not in ALGOS:
            raise ConfigError(f"--algo must be one of {', '.join(ALGOS)}, got {self.algo!r}")
        try:
            self.features = validate_feature_groups(self.features)
        except ValueError:
            raise ConfigError(f"--features must be a comma-separated list of {', '.join(FEATURE_GROUPS)}, got {','.join(self.features) or '(empty)'}") from None
        if self.eval_scenarios not in SCENARIO_SETS:
            raise ConfigError(f"--eval-scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {self.eval_scenarios!r}")
        sets = self.scenarios.split(",") if isinstance(self.scenarios, str) else [None]
        if not all(name in SCENARIO_SETS for name in sets) or len(set(sets)) != len(sets):
            raise ConfigError(f"--scenarios must be one or more of {', '.join(sorted(SCENARIO_SETS))}, comma-separated without repeats, got {self.scenarios!r}")
        for name, low in (("timesteps", 1), ("n_envs", 1), ("eval_episodes", 1), ("checkpoint_freq", 1), ("torch_threads", 1), ("eval_freq", 0), ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
        if not isinstance(self.normalize, bool):  # bool("maybe") would be True
            raise ConfigError(f"hyperparams normalize must be true or false, got {self.normalize!r}")
        if len(sets) > self.n_envs:
            raise ConfigError(f"--scenarios {self.scenarios} deals {len(sets)} sets to the training environments: --n-envs must be at least {len(sets)}, got {self.n_envs}")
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
    """The ``prosgrasp/ProstheticGrasp-v1`` entry of ``<algo>.yml`` (or of ``path``)."""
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
