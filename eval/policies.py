"""Policies by name or path, loaded without running code from their files.

A policy is ``"rule-based"`` (``agents.RuleBasedController``), ``"zero"`` (adds nothing),
``"load-ratio"`` (``agents.LoadRatioRule``: the user's force scaled by the FSR-read load),
``"pretrained"`` (the shipped default, ``agents/pretrained/ppo_default``),
``"pretrained-gentle"`` (the shipped gentle policy, ``agents/pretrained/ppo_gentle``) or a
trained SB3 model:

- a run folder of ``python -m train`` (its ``final_model.zip``, or while it trains the
  periodic evaluation's ``best_model.zip``), or a model ``.zip`` inside one: run with its own
  feature groups and environment options (the run's ``config.yml``) and its own VecNormalize
  statistics (``best_vecnormalize.npz`` beside ``best_model.zip``, ``vecnormalize.npz``
  beside ``final_model.zip``);
- an rl_zoo3 run folder (``<env>/args.yml`` inside it; its final model, as rl_zoo3's enjoy
  loads it, else ``best_model.zip``), or its model ``.zip``: the algorithm
  and ``env_kwargs`` (``feature_groups`` among them) from ``args.yml``; its pickled
  ``vecnormalize.pkl`` is read only with ``LoadOptions(trust_pickle=True)``;
- any other SB3 ``.zip``: the algorithm told from the file, the feature groups from its
  observation's shape where one set fits (else ``LoadOptions(features=...)``).

No model file runs code when loaded (``train.model_files``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# The run's environment options that define what the policy observes and does; every
# other option (disturbances, rewards, duration) is the evaluator's, the same for all.
POLICY_ENV_KEYS = ("policy_period_ms", "fsr_history_ms", "max_added_force_n", "sensor_noise", "action_unit")


class PolicyError(ValueError):
    """A policy that cannot be loaded, said in one line."""


@dataclass
class LoadedPolicy:
    name: str
    act: object  # (observation) -> action
    reset: object  # () -> None, at each episode start
    feature_groups: list[str] | None
    normalize: object | None  # (observation) -> normalised observation
    # The run's own environment options; what a policy acts in is always its own (newtons unless
    # its run trained in multiples of the desired force), whatever the evaluation's options say.
    env_kwargs: dict = field(default_factory=lambda: {"action_unit": "N"})


@dataclass(frozen=True)
class LoadOptions:
    """How trained policies are read (``python -m eval --features/--trust-pickle``)."""

    features: tuple[str, ...] | None = None  # the feature groups of a model without a prosgrasp config.yml
    trust_pickle: bool = False  # read a pickled vecnormalize.pkl (rl_zoo3's), which runs code


PRETRAINED = "pretrained"  # the shipped default policy, agents/pretrained/ppo_default
# The shipped policies by name: what train.default_job's --job makes, under agents/pretrained/.
PRETRAINED_FOLDERS = {PRETRAINED: "ppo_default", "pretrained-gentle": "ppo_gentle"}
LOAD_RATIO = "load-ratio"  # agents.LoadRatioRule at its defaults
# The policies a command can be given, in words for its --help and messages.
NAMED = f"a run folder of python -m train or rl_zoo3, a model .zip, {', '.join(PRETRAINED_FOLDERS)}, rule-based, {LOAD_RATIO} or zero"


def pretrained_dir(name: str = PRETRAINED) -> Path:
    """The folder of the shipped policy ``name`` (a key of ``PRETRAINED_FOLDERS``), inside the
    installed ``agents`` package."""
    import agents

    return Path(agents.__file__).parent / "pretrained" / PRETRAINED_FOLDERS[name]


def load_policy(spec: str, options: LoadOptions = LoadOptions()) -> LoadedPolicy:
    """Resolve a policy name or path (see the module docstring)."""
    if spec == "zero":
        return LoadedPolicy("zero", lambda obs: np.zeros(1, dtype=np.float32), lambda: None, None, None)
    if spec == "rule-based":
        from agents import RuleBasedController

        import gymnasium as gym

        import envs

        env = gym.make(envs.ENV_ID)
        controller = RuleBasedController.for_env(env)
        env.close()
        return LoadedPolicy("rule-based", lambda obs: controller.predict(obs)[0], controller.reset, None, None)
    if spec == LOAD_RATIO:
        from agents import LoadRatioRule
        from agents.load_ratio import FEATURE_GROUPS

        import gymnasium as gym

        import envs

        env = gym.make(envs.ENV_ID, feature_groups=list(FEATURE_GROUPS))
        rule = LoadRatioRule.for_env(env)
        env.close()
        return LoadedPolicy(LOAD_RATIO, lambda obs: rule.predict(obs)[0], rule.reset, list(FEATURE_GROUPS), None)
    if spec in PRETRAINED_FOLDERS:
        return _load_trained(pretrained_dir(spec), options, name=spec)
    return _load_trained(Path(spec), options)


@dataclass
class _Source:
    """Where a trained policy's parts are: its model, algorithm, observation and statistics."""

    model_path: Path
    algo: str | None  # None: tell it from the model file
    features: list[str] | None  # None: the raw observation, or tell it from the model's shape
    env_kwargs: dict
    stats: Path | None  # VecNormalize statistics, None where the policy saw raw observations
    hyperparams: dict = field(default_factory=dict)
    base_policy: str = "none"  # a python -m train run's --base-policy: what its action means


def _zoo_run(folder: Path) -> Path | None:
    """The rl_zoo3 run folder's settings folder (``<env>/args.yml``), or None."""
    hits = sorted(p.parent for p in folder.glob("*/args.yml"))
    return hits[0] if hits else None


def _source(path: Path) -> _Source:
    if path.is_dir():
        settings = _zoo_run(path)
        if settings is not None:
            return _zoo_source(path, settings, None)
        # The final model, as the default job ships; the periodic evaluation's best one by path.
        model_path = path / "final_model.zip" if (path / "final_model.zip").exists() else path / "best_model.zip"
    else:
        model_path = path
    if not model_path.is_file():
        raise PolicyError(f"{model_path}: no such model file (pass {NAMED})")
    # A prosgrasp run folder holds config.yml: beside the model, or above a checkpoint or best/.
    run_dir = next((p for p in (model_path.parent, *model_path.parents[:3]) if (p / "config.yml").is_file() and (p / "run.json").is_file()), None)
    if run_dir is not None:
        return _prosgrasp_source(model_path, run_dir)
    settings = _zoo_run(model_path.parent)
    if settings is not None:
        return _zoo_source(model_path.parent, settings, model_path)
    # A plain SB3 zip: statistics only where a VecNormalize file sits beside it.
    stats = next((p for p in (model_path.with_name("vecnormalize.npz"), model_path.with_name("vecnormalize.pkl")) if p.exists()), None)
    return _Source(model_path, None, None, {}, stats)


def _prosgrasp_source(model_path: Path, run_dir: Path) -> _Source:
    import yaml

    from train.algos import ALGORITHMS
    from train.config import BASE_POLICIES

    try:
        config = yaml.safe_load((run_dir / "config.yml").read_text())
    except (OSError, yaml.YAMLError):
        raise PolicyError(f"{run_dir}/config.yml is unreadable: cannot tell the policy's feature groups") from None
    if not isinstance(config, dict):
        raise PolicyError(f"{run_dir}/config.yml is not a run configuration")
    if config.get("algo") not in ALGORITHMS:
        raise PolicyError(f"{run_dir}/config.yml names an unknown algo {config.get('algo')!r}")
    run_kwargs = dict(config.get("env_kwargs") or {})
    base_policy = config.get("base_policy", "none")  # runs from before prosgrasp 0.6 have none
    if base_policy not in BASE_POLICIES:
        raise PolicyError(f"{run_dir}/config.yml names an unknown base_policy {base_policy!r} (one of {', '.join(BASE_POLICIES)})")
    stats = None
    if config.get("normalize", True):
        name = "best_vecnormalize" if model_path.name == "best_model.zip" else "vecnormalize"
        npz, pkl = model_path.with_name(f"{name}.npz"), model_path.with_name(f"{name}.pkl")
        stats = pkl if pkl.exists() and not npz.exists() else npz
    return _Source(model_path, config["algo"], list(config.get("features", ["fsr_window"])), {k: v for k, v in run_kwargs.items() if k in POLICY_ENV_KEYS}, stats, dict(config.get("hyperparams") or {}), base_policy)


def _zoo_source(folder: Path, settings: Path, model_path: Path | None) -> _Source:
    from train.algos import ALGORITHMS

    args = _read_zoo_yaml(settings / "args.yml")
    hyperparams = _read_zoo_yaml(settings / "config.yml") if (settings / "config.yml").exists() else {}
    if model_path is None:
        # rl_zoo3's own enjoy.py loads the final model unless told --load-best.
        model_path = folder / f"{settings.name}.zip" if (folder / f"{settings.name}.zip").exists() else folder / "best_model.zip"
    if not model_path.is_file():
        raise PolicyError(f"{model_path}: the rl_zoo3 run folder {folder} has no model file")
    algo = str(args.get("algo", ""))
    if algo not in ALGORITHMS:
        raise PolicyError(f"{settings / 'args.yml'} names algo {algo!r}; prosgrasp evaluates {', '.join(ALGORITHMS)}")
    env_kwargs = dict(args.get("env_kwargs") or {})
    features = env_kwargs.pop("feature_groups", None)
    if isinstance(features, str):
        features = [g for g in features.split(",") if g]
    stats = settings / "vecnormalize.pkl" if hyperparams.get("normalize") else None
    return _Source(model_path, algo, list(features) if features else None, {k: v for k, v in env_kwargs.items() if k in POLICY_ENV_KEYS}, stats, {})


def _read_zoo_yaml(path: Path) -> dict:
    """rl_zoo3's ``args.yml``/``config.yml``: YAML whose one tag is an OrderedDict (a list of
    pairs), read by a safe loader that builds a dict for that tag and nothing else."""
    import yaml

    class ZooLoader(yaml.SafeLoader):
        pass

    def ordered_dict(loader, node):
        pairs = loader.construct_sequence(node.value[0], deep=True) if isinstance(node, yaml.SequenceNode) and node.value else []
        return {key: value for key, value in pairs}

    ZooLoader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", ordered_dict)
    try:
        data = yaml.load(path.read_text(), Loader=ZooLoader)  # noqa: S506 (a SafeLoader with one extra tag)
    except (OSError, yaml.YAMLError, ValueError, TypeError) as exc:
        raise PolicyError(f"{path} is not a readable rl_zoo3 settings file ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise PolicyError(f"{path} is not a mapping of rl_zoo3 settings")
    return data


def _guess_algo(data: dict, model_path: Path) -> str:
    """The algorithm of a plain SB3 zip, from its policy class's module (PPO's and A2C's are
    one class: PPO has a clip range)."""
    from train.algos import ALGORITHMS, algo_class

    module = str((data.get("policy_class") or {}).get("__module__", ""))
    found = []
    for name in ALGORITHMS:
        if module in {cls.__module__ for cls in algo_class(name).policy_aliases.values()}:
            found.append(name)
    if "ppo" in found and "clip_range" in data:
        found = [n for n in found if n in ("ppo", "recurrent_ppo") and (n == "ppo") == ("_last_lstm_states" not in data)]
    if len(found) != 1:
        raise PolicyError(f"{model_path}: cannot tell its algorithm from the file (policy class from {module or 'unknown'}); prosgrasp evaluates {', '.join(ALGORITHMS)}")
    return found[0]


def _features_for_shape(shape: tuple[int, ...], env_kwargs: dict, model_path: Path) -> list[str] | None:
    """The feature groups whose observation has ``shape``: the raw observation (None) or the
    one set of groups that fits; several fit or none: ask for ``--features``."""
    import itertools

    from features.observations import FEATURE_GROUPS

    candidates = [None] + [list(c) for r in range(1, len(FEATURE_GROUPS) + 1) for c in itertools.combinations(FEATURE_GROUPS, r)]
    raw = _observation_shape(None, env_kwargs)
    fitting = [c for c in candidates if (raw if c in (None, ["fsr_window"]) else _observation_shape(c, env_kwargs)) == shape]
    if fitting and all(c in (None, ["fsr_window"]) for c in fitting):
        return None  # the raw observation is the FSR window alone
    if len(fitting) != 1:
        options = "; ".join(",".join(c) for c in fitting if c) or "none"
        raise PolicyError(f"{model_path} observes shape {shape}: pass --features (groups that fit: {options})")
    return fitting[0]


def _load_trained(path: Path, options: LoadOptions, name: str | None = None) -> LoadedPolicy:
    from train import model_files
    from train.algos import algo_class

    source = _source(path)
    try:
        data = model_files.model_data(source.model_path)
        algo_name = source.algo or _guess_algo(data, source.model_path)
        features = list(options.features) if options.features is not None else source.features
        if options.features is None and source.algo is None:  # a plain SB3 zip: tell them from its observation's shape
            features = _features_for_shape(model_files.saved_shape(data, "observation_space") or (), source.env_kwargs, source.model_path)
        import gymnasium as gym

        import envs

        try:
            from agents.load_ratio import with_base_policy

            # With a base policy its action space is the model's.
            env = with_base_policy(gym.make(envs.ENV_ID, feature_groups=features, **source.env_kwargs), source.base_policy)
        except (TypeError, ValueError) as exc:
            raise PolicyError(f"{source.model_path}: its settings do not make an environment: {exc}") from None
        saved = model_files.saved_shape(data, "observation_space")
        if saved is not None and saved != tuple(env.observation_space.shape):
            raise PolicyError(
                f"{source.model_path} observes shape {saved}, but its features {','.join(features or ['raw'])} give "
                f"{tuple(env.observation_space.shape)}: the model is from another feature set (pass --features)"
            )
        model = model_files.load_model(algo_class(algo_name), source.model_path, observation_space=env.observation_space, action_space=env.action_space,
                                       hyperparams=source.hyperparams, trust_pickle=options.trust_pickle)
        env.close()
    except model_files.UnsafeFileError as exc:
        raise PolicyError(str(exc)) from None
    except PolicyError:
        raise
    except Exception as exc:  # a corrupt zip raises many kinds
        raise PolicyError(f"{source.model_path} is not a loadable model ({type(exc).__name__}: {str(exc).strip().splitlines()[0][:100] if str(exc).strip() else ''})") from None
    trained_on = getattr(model, "prosgrasp_features", None)  # recorded by train.run since it was added
    if trained_on is not None and features is not None and list(trained_on) != list(features):
        raise PolicyError(f"{source.model_path} was trained on features {','.join(trained_on)}, but its settings say {','.join(features)}: the model is from another feature set")
    normalize = _normalizer(source.stats, tuple(env.observation_space.shape), options) if source.stats is not None else None

    # A recurrent policy carries its LSTM state from step to step; the others ignore it.
    memory = {"state": None, "start": np.ones(1, dtype=bool)}

    def act(obs):
        action, memory["state"] = model.predict(obs, state=memory["state"], episode_start=memory["start"], deterministic=True)
        memory["start"] = np.zeros(1, dtype=bool)
        return action

    def reset():
        memory["state"], memory["start"] = None, np.ones(1, dtype=bool)

    if source.base_policy != "none":
        # The model's action scales the rule's grip, which reads the raw observation: the policy
        # normalises its own input here, and the evaluator hands it the raw one.
        on_rule, model_act, norm = env, act, normalize or (lambda x: x)

        def act(obs):  # noqa: F811
            return on_rule.command(model_act(norm(obs)), obs)[0]

        normalize = None
    return LoadedPolicy(name or str(path), act, reset, features, normalize, {"action_unit": "N", **source.env_kwargs})


def _normalizer(stats: Path, expected: tuple[int, ...], options: LoadOptions):
    """``obs -> normalised obs`` with the statistics of ``stats`` (``.npz``; a ``.pkl`` with
    ``--trust-pickle`` only)."""
    from train import model_files

    if stats.suffix == ".pkl":
        if not options.trust_pickle:
            raise PolicyError(f"{stats} is a pickle, which runs code when read; pass --trust-pickle if its source is trusted")
        import pickle

        try:
            with stats.open("rb") as fh:
                vec = pickle.load(fh)  # noqa: S301 (the user vouched for it with --trust-pickle)
            mean, var, clip, eps = vec.obs_rms.mean, vec.obs_rms.var, vec.clip_obs, vec.epsilon
        except Exception:  # missing, truncated, or not a pickle of VecNormalize
            raise PolicyError(f"{stats} is corrupt: the policy's observation statistics") from None
    else:
        try:
            arrays = model_files.read_npz(stats, ["obs_rms_mean", "obs_rms_var", "clip_obs", "epsilon"])
        except model_files.UnsafeFileError as exc:
            raise PolicyError(f"{exc}: the policy's observation statistics") from None
        mean, var, clip, eps = arrays["obs_rms_mean"], arrays["obs_rms_var"], float(arrays["clip_obs"]), float(arrays["epsilon"])
    if tuple(np.shape(mean)) != expected:
        raise PolicyError(f"{stats} normalises shape {tuple(np.shape(mean))}, the model observes {expected}: statistics from another run")

    def normalize(obs, mean=np.asarray(mean), std=np.sqrt(np.asarray(var) + eps), clip=clip):
        return np.clip((obs - mean) / std, -clip, clip).astype(np.float32)

    return normalize


def _observation_shape(features, env_kwargs) -> tuple[int, ...]:
    import gymnasium as gym

    import envs

    try:
        env = gym.make(envs.ENV_ID, feature_groups=features, **env_kwargs)
    except (TypeError, ValueError) as exc:
        raise PolicyError(f"the policy's settings do not make an environment: {exc}") from None
    shape = tuple(env.observation_space.shape)
    env.close()
    return shape
