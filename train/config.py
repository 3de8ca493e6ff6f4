"""A training run's configuration: command-line options over per-algorithm YAML hyperparameters.

Hyperparameters live in ``train/hyperparams/<algo>.yml``, keyed by environment id as in
rl-baselines3-zoo, with plain values only (numbers, strings, lists, mappings; nothing is
``eval``-ed), and each file loads in rl_zoo3 unchanged
(``python -m rl_zoo3.train --algo ppo --env prosgrasp/ProstheticGrasp-v1 --gym-packages envs
-conf train/hyperparams/ppo.yml``).  So the files keep to the keys and values the zoo takes:

* ``n_timesteps`` is rl_zoo3's training budget, which the zoo requires in every file.
  ``python -m train`` ignores it (it is one of ``RUN_KEYS``, checked to be an integer >= 1):
  its budget is ``--timesteps`` (a sweep's ``timesteps``), whose default, 100 000 steps, is
  what the shipped files give.
* Action noise is the zoo's ``noise_type: normal`` with ``noise_std``; ``TrainConfig.validate``
  resolves it into the ``action_noise: {type: normal, sigma}`` that ``config.yml`` records.
* ``policy_kwargs.net_arch`` may be a list or a ``{pi: [...], vf: [...]}`` mapping.
  ``policy_kwargs.activation_fn`` may name a ``torch.nn`` class (``ReLU``) in ``--hyperparams``
  or a ``--config`` file, but rl_zoo3 would call that string, so the shipped files leave it at
  SB3's default (``Tanh`` for PPO's and RecurrentPPO's policies).

Hyperparameters that SB3 accepts at construction but would only fail on (or silently
misuse) mid-run, such as ``gamma: 2.0``, are checked against ``HYPERPARAM_RANGES`` by
``TrainConfig.validate``, before the first step and before a run folder exists.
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

# python -m train --base-policy: what the policy's action means (agents.load_ratio.with_base_policy
# wraps the environment by this name; listed here, so that reading a config imports no agents).
BASE_POLICIES = ("none", "load-ratio", "load-ratio-soft-walls")
# The feature groups each base policy's rule reads (agents.load_ratio.OnLoadRatio).
BASE_POLICY_GROUPS = {"load-ratio": ("load",), "load-ratio-soft-walls": ("load", "stiffness")}

HYPERPARAMS_DIR = Path(__file__).with_name("hyperparams")
# Keys of a hyperparameter file that configure the run rather than the SB3 algorithm
# (n_timesteps: rl_zoo3's budget, ignored here; see the module docstring).
RUN_KEYS = ("n_envs", "normalize", "n_timesteps")
MAX_SEED = 2**31 - 1  # the evaluation environments' seeds are seed + 10000 and must stay below 2**32


# Environment keywords that other options set, and those options.
ENV_KWARGS_OWNERS = {"feature_groups": "--features", "scenario": "--scenarios"}


class ConfigError(ValueError):
    """A bad option or file, said in one line."""


# ``normalize`` as a mapping: VecNormalize's own arguments, its defaults for the keys left out
# (observations and rewards normalised), rewards by the algorithm's gamma: what rl_zoo3 does with
# the same mapping. ``true`` alone normalises observations only (prosgrasp's meaning before 0.4;
# rl_zoo3 reads ``normalize: true`` as both).
NORMALIZE_KEYS = {"norm_obs": bool, "norm_reward": bool, "clip_obs": float, "clip_reward": float}


def check_normalize(value) -> None:
    """``normalize`` is true, false or a mapping of ``NORMALIZE_KEYS`` (clips > 0)."""
    if isinstance(value, bool):  # bool("maybe") would be True
        return
    if not isinstance(value, dict) or not value or set(value) - set(NORMALIZE_KEYS):
        raise ConfigError(f"hyperparams normalize must be true, false or a mapping of {', '.join(NORMALIZE_KEYS)}, got {value!r}")
    for key, kind in NORMALIZE_KEYS.items():
        v = value.get(key)
        if v is None:
            continue
        if kind is bool and not isinstance(v, bool):
            raise ConfigError(f"hyperparams normalize.{key} must be true or false, got {v!r}")
        if key == "norm_obs" and v is False:
            # The evaluator and the periodic evaluation normalise observations with the saved statistics.
            raise ConfigError("hyperparams normalize.norm_obs must be true in a mapping (normalize: false turns VecNormalize off)")
        if kind is float and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0):
            raise ConfigError(f"hyperparams normalize.{key} must be a number > 0, got {v!r}")


def vecnormalize_kwargs(normalize, gamma: float) -> dict:
    """VecNormalize's arguments for a ``normalize`` setting (observations only for ``true``)."""
    if not isinstance(normalize, dict):
        return {"norm_obs": True, "norm_reward": False}
    kwargs = {"norm_obs": True, "norm_reward": True}  # VecNormalize's defaults, as rl_zoo3 passes them
    kwargs.update({k: (float(v) if NORMALIZE_KEYS[k] is float else v) for k, v in normalize.items()})
    kwargs["gamma"] = float(gamma)
    return kwargs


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
    base_policy: str = setting("none", "what the action means: none (the added force, N); load-ratio (a in [-10, 10] asks for (1 + a/10) times the user's force scaled by the load's growth, agents.LoadRatioRule at s = 1; needs the load group); load-ratio-soft-walls (the same on the rule at s = 0.8, twice that on a paper cup's soft wall; needs load and stiffness)")
    scenarios: str = setting("train", f"scenario set to train on: {', '.join(sorted(SCENARIO_SETS))}; comma-separated sets are dealt to the training environments in turn (n_envs at least their number)")
    eval_scenarios: str = setting("val", "scenario set of the periodic evaluation that keeps the best model")
    timesteps: int = setting(100_000, "environment steps to train for (policy steps, not physics steps; PPO trains whole rollouts of n_steps x n_envs, so it may run past this)", unit="steps")
    seed: int = setting(0, "one seed for python, numpy, torch and the environments")
    n_envs: int = setting(1, "parallel environments (DummyVecEnv)", from_hyperparams=True)
    normalize: bool | dict = setting(True, "VecNormalize: true normalises observations; a mapping of norm_obs, norm_reward, clip_obs, clip_reward (rl_zoo3's form) may also normalise rewards, by gamma (statistics saved with every checkpoint)", option=False, from_hyperparams=True)
    eval_freq: int = setting(10_000, "evaluate every this many environment steps (0: never)", unit="steps")
    eval_episodes: int = setting(10, "episodes per evaluation", unit="episodes")
    checkpoint_freq: int = setting(10_000, "checkpoint every this many environment steps", unit="steps")
    torch_threads: int = setting(1, "torch threads (torch.set_num_threads); 1 makes a seed reproduce the same model")
    init_from: str = setting("", "a finished python -m train run folder whose final model (weights and optimiser state) and observation and return statistics this run starts from, to fine-tune it; the same algo, features, base policy and normalisation; an off-policy algorithm's replay buffer starts empty (empty: a fresh model)")
    env_kwargs: dict = setting({}, f"extra keyword arguments of {ENV_ID}", option=False)
    scenario_env_kwargs: dict = setting({}, "per training scenario set, keyword arguments that its environments take over env_kwargs (--env-kwargs SET:KEY=VALUE), e.g. a reward weight on stress only; the periodic evaluation takes them too where it evaluates on that set", option=False)
    hyperparams: dict = setting({}, f"SB3 constructor arguments: the hyperparameter file's (less {', '.join(RUN_KEYS)}), then --hyperparams overrides", option=False)

    def validate(self) -> "TrainConfig":
        if self.algo not in ALGOS:
            raise ConfigError(f"--algo must be one of {', '.join(ALGOS)}, got {self.algo!r}")
        try:
            self.features = validate_feature_groups(self.features)
        except ValueError:
            raise ConfigError(f"--features must be a comma-separated list of {', '.join(FEATURE_GROUPS)}, got {','.join(self.features) or '(empty)'}") from None
        if self.base_policy not in BASE_POLICIES:
            raise ConfigError(f"--base-policy must be one of {', '.join(BASE_POLICIES)}, got {self.base_policy!r}")
        missing = [g for g in BASE_POLICY_GROUPS.get(self.base_policy, ()) if g not in self.features]
        if missing:
            raise ConfigError(f"--base-policy {self.base_policy} reads the {' and '.join(missing)} group: add {','.join(missing)} to --features (got {','.join(self.features)})")
        if self.eval_scenarios not in SCENARIO_SETS:
            raise ConfigError(f"--eval-scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {self.eval_scenarios!r}")
        sets = self.scenarios.split(",") if isinstance(self.scenarios, str) else [None]
        if not all(name in SCENARIO_SETS for name in sets) or len(set(sets)) != len(sets):
            raise ConfigError(f"--scenarios must be one or more of {', '.join(sorted(SCENARIO_SETS))}, comma-separated without repeats, got {self.scenarios!r}")
        for name, low in (("timesteps", 1), ("n_envs", 1), ("eval_episodes", 1), ("checkpoint_freq", 1), ("torch_threads", 1), ("eval_freq", 0), ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {value!r}")
        check_normalize(self.normalize)
        if len(sets) > self.n_envs:
            raise ConfigError(f"--scenarios {self.scenarios} deals {len(sets)} sets to the training environments: --n-envs must be at least {len(sets)}, got {self.n_envs}")
        if self.seed > MAX_SEED:
            # numpy and SB3 take 32-bit seeds, and the environments' seeds run above this one.
            raise ConfigError(f"--seed must be an integer in [0, {MAX_SEED}], got {self.seed}")
        if not isinstance(self.env_kwargs, dict) or not all(isinstance(k, str) for k in self.env_kwargs):
            raise ConfigError(f"env_kwargs must be a mapping of the environment's keyword arguments, got {self.env_kwargs!r}")
        per_set = self.scenario_env_kwargs
        if not isinstance(per_set, dict) or not all(isinstance(kw, dict) and all(isinstance(k, str) for k in kw) for kw in per_set.values()):
            raise ConfigError(f"scenario_env_kwargs must map scenario sets to keyword arguments, got {per_set!r}")
        for kw in (self.env_kwargs, *per_set.values()):
            for key, owner in ENV_KWARGS_OWNERS.items():
                if key in kw:  # a hand-edited config.yml; the command line refuses it earlier
                    raise ConfigError(f"env_kwargs must not set {key}: it is {owner}")
        stray = sorted(set(per_set) - set(sets))
        if stray:
            raise ConfigError(f"--env-kwargs {stray[0]}:KEY=VALUE names a set this run does not train on; --scenarios is {self.scenarios}")
        if self.base_policy != "none" and any(kw.get("action_unit", "N") != "N" for kw in (self.env_kwargs, *per_set.values())):
            raise ConfigError(f"--base-policy {self.base_policy} scales the rule's grip itself: drop action_unit from --env-kwargs")
        if not isinstance(self.init_from, str):
            raise ConfigError(f"--init-from must be a run folder's path, got {self.init_from!r}")
        if not isinstance(self.hyperparams, dict):
            raise ConfigError(f"hyperparams must be a mapping of SB3 arguments, got {self.hyperparams!r}")
        self.hyperparams = resolve_action_noise(self.hyperparams)
        check_hyperparams(self.algo, self.hyperparams, self.n_envs)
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
    except UnicodeDecodeError:
        raise ConfigError(f"{what}{path} is not a text file, so not YAML") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path} is not valid YAML: {str(exc).splitlines()[0]}") from None


def load_hyperparams(algo: str, path: Path | None = None) -> dict:
    """The ``prosgrasp/ProstheticGrasp-v1`` entry of ``<algo>.yml`` (or of ``path``)."""
    path = path or HYPERPARAMS_DIR / f"{algo}.yml"
    data = read_yaml(path)
    if not isinstance(data, dict) or ENV_ID not in data or not isinstance(data[ENV_ID], dict):
        raise ConfigError(f"{path} has no mapping for {ENV_ID}")
    hyper = dict(data[ENV_ID])
    budget = hyper.get("n_timesteps")
    if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int) or budget < 1):
        # rl_zoo3 reads it with int(); python -m train ignores it (--timesteps is its budget).
        raise ConfigError(f"{path}: n_timesteps (rl_zoo3's budget) must be an integer >= 1, got {budget!r}")
    return hyper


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


# -- the hyperparameters' ranges ---------------------------------------------------------


@dataclass(frozen=True)
class Range:
    """What one SB3 hyperparameter may be: an ``int`` or any real ``number`` (finite) in
    ``low``..``high`` (``None``: unbounded; ``open_low``/``open_high``: the bound excluded),
    or one of ``also`` (``None``, ``-1``, ...).  ``schedule``: SB3 itself refuses a value that
    is not a number while building the model (a schedule, e.g. rl_zoo3's ``lin_0.001``), so
    only numbers are checked here."""

    kind: str  # "int", "number" or "bool"
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    open_high: bool = False
    also: tuple = ()
    schedule: bool = False

    def allows(self, value) -> bool:
        if any(value == a and type(value) is type(a) for a in self.also):
            return True
        if self.kind == "bool":
            return isinstance(value, bool)
        numeric = (int,) if self.kind == "int" else (int, float)
        if isinstance(value, bool) or not isinstance(value, numeric) or not math.isfinite(value):
            return False
        if self.low is not None and (value <= self.low if self.open_low else value < self.low):
            return False
        if self.high is not None and (value >= self.high if self.open_high else value > self.high):
            return False
        return True

    def describe(self) -> str:
        if self.kind == "bool":
            text = "true or false"
        else:
            noun = "an integer" if self.kind == "int" else "a number"
            if self.low is not None and self.high is not None:
                text = f"{noun} in {'(' if self.open_low else '['}{_num(self.low)}, {_num(self.high)}{')' if self.open_high else ']'}"
            elif self.low is not None:
                text = f"{noun} {'>' if self.open_low else '>='} {_num(self.low)}"
            elif self.high is not None:
                text = f"{noun} {'<' if self.open_high else '<='} {_num(self.high)}"
            else:
                text = noun
        for a in self.also:
            text += f" or {'null' if a is None else a}"
        return text


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


ON_POLICY = ("ppo", "recurrent_ppo")
ENTROPY_TUNED = ("sac", "tqc", "crossq")  # ent_coef may also be "auto" or "auto_<initial value>"
# What each hyperparameter may be, read off SB3 2.x's and sb3-contrib's sources: a value
# outside these either fails only after training has started (gamma 2 overflows the
# returns; policy_delay 0 divides by zero at the first update; a batch of one makes the
# normalised advantages, or CrossQ's batch renormalisation, NaN) or silently trains nothing
# (n_epochs 0, gradient_steps 0).  A key an algorithm does not take is refused by SB3 itself
# when check_buildable builds the model.
HYPERPARAM_RANGES: dict[str, Range] = {
    "gamma": Range("number", 0, 1),
    "gae_lambda": Range("number", 0, 1),
    "learning_rate": Range("number", 0, open_low=True, schedule=True),
    "clip_range": Range("number", 0, open_low=True, schedule=True),
    "clip_range_vf": Range("number", 0, open_low=True, also=(None,), schedule=True),
    "n_steps": Range("int", 1),  # PPO's rollout length; the off-policy algorithms' n-step returns
    "batch_size": Range("int", 1),  # at least 2 where a batch is normalised (batch_size_min)
    "n_epochs": Range("int", 1),
    "ent_coef": Range("number", 0),
    "vf_coef": Range("number", 0),
    "max_grad_norm": Range("number", 0, open_low=True),
    "target_kl": Range("number", 0, open_low=True, also=(None,)),
    "normalize_advantage": Range("bool"),
    "use_sde": Range("bool"),
    "use_sde_at_warmup": Range("bool"),
    "sde_sample_freq": Range("int", -1),  # -1 (or 0): only at the start of a rollout
    "stats_window_size": Range("int", 1),
    "tau": Range("number", 0, 1, open_low=True),
    "buffer_size": Range("int", 1),
    "learning_starts": Range("int", 0),
    "train_freq": Range("int", 1),
    "gradient_steps": Range("int", 1, also=(-1,)),
    "optimize_memory_usage": Range("bool"),
    "policy_delay": Range("int", 1),
    "target_policy_noise": Range("number", 0),
    "target_noise_clip": Range("number", 0),
    "target_update_interval": Range("int", 1),
    "top_quantiles_to_drop_per_net": Range("int", 0),
}


def batch_size_min(algo: str, hyperparams: dict) -> int:
    """The least batch SB3 trains on without NaN: 2 where advantages are normalised (PPO's
    default) or the critic renormalises its batch (CrossQ), else 1."""
    if algo in ON_POLICY and hyperparams.get("normalize_advantage", True):
        return 2
    return 2 if algo == "crossq" else 1


def check_hyperparams(algo: str, hyperparams: dict, n_envs: int) -> None:
    """Refuse, in one line naming the key and what is allowed, a hyperparameter outside
    ``HYPERPARAM_RANGES`` (and the limits that depend on other keys)."""
    for key, rule in HYPERPARAM_RANGES.items():
        if key not in hyperparams:
            continue
        value = hyperparams[key]
        if key == "ent_coef" and algo in ENTROPY_TUNED and isinstance(value, str):
            if not _auto_ent_coef(value):
                raise ConfigError(f"hyperparams ent_coef must be a number >= 0, auto or auto_<initial value > 0>, got {value!r}")
            continue
        if key == "batch_size":
            rule = dataclasses.replace(rule, low=batch_size_min(algo, hyperparams))
        if rule.schedule and (isinstance(value, bool) or not isinstance(value, (int, float))):
            continue  # SB3 refuses it while building the model
        if not rule.allows(value):
            why = ""
            if key == "batch_size" and rule.low == 2:
                why = " (CrossQ renormalises each batch)" if algo == "crossq" else " (the advantages are normalised over each batch)"
            raise ConfigError(f"hyperparams {key} must be {rule.describe()}{why}, got {value!r}")
    if algo in ON_POLICY and hyperparams.get("normalize_advantage", True):
        n_steps = hyperparams.get("n_steps", 2048 if algo == "ppo" else 128)
        if n_steps * n_envs < 2:
            raise ConfigError(f"hyperparams n_steps x n_envs must be > 1 (the advantages are normalised over the rollout), got n_steps={n_steps}, n_envs={n_envs}")
    if algo == "tqc" and "top_quantiles_to_drop_per_net" in hyperparams:
        policy_kwargs = hyperparams.get("policy_kwargs") or {}
        n_quantiles = policy_kwargs.get("n_quantiles", 25) if isinstance(policy_kwargs, dict) else 25
        if isinstance(n_quantiles, int) and hyperparams["top_quantiles_to_drop_per_net"] >= n_quantiles:
            raise ConfigError(f"hyperparams top_quantiles_to_drop_per_net must be an integer in [0, {n_quantiles - 1}] (below policy_kwargs.n_quantiles, {n_quantiles}), got {hyperparams['top_quantiles_to_drop_per_net']}")


def _auto_ent_coef(text: str) -> bool:
    if text == "auto":
        return True
    head, sep, initial = text.partition("_")
    try:
        return head == "auto" and bool(sep) and math.isfinite(float(initial)) and float(initial) > 0
    except ValueError:
        return False


def resolve_action_noise(hyperparams: dict) -> dict:
    """``hyperparams`` with rl_zoo3's ``noise_type: normal`` and ``noise_std`` resolved into
    the ``action_noise: {type: normal, sigma}`` that ``train.run`` builds SB3's noise from."""
    if "noise_type" not in hyperparams and "noise_std" not in hyperparams:
        return hyperparams
    hyper = dict(hyperparams)
    kind, std = hyper.pop("noise_type", None), hyper.pop("noise_std", None)
    if "action_noise" in hyper:
        raise ConfigError("hyperparams give action noise twice: noise_type/noise_std (as in the hyperparameter files) or action_noise, not both")
    if kind != "normal":
        raise ConfigError(f"hyperparams noise_type must be normal (with noise_std), got {kind!r}")
    if isinstance(std, bool) or not isinstance(std, (int, float)) or not math.isfinite(std) or std < 0:
        raise ConfigError(f"hyperparams noise_std must be a number >= 0 (with noise_type: normal), got {std!r}")
    hyper["action_noise"] = {"type": "normal", "sigma": float(std)}
    return hyper
