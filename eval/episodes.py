"""Run policies on the same scenario seeds and measure each episode.

A policy is ``"rule-based"`` (``agents.RuleBasedController``), ``"zero"`` (adds nothing),
``"pretrained"`` (the shipped default, ``agents/pretrained/ppo_default``) or a trained SB3
model:

- a run folder of ``python -m train``, or a model ``.zip`` inside one: run with its own
  feature groups and environment options (the run's ``config.yml``) and its own VecNormalize
  statistics (``best_vecnormalize.npz`` beside ``best_model.zip``, ``vecnormalize.npz``
  beside ``final_model.zip``);
- an rl_zoo3 run folder (``<env>/args.yml`` inside it), or its model ``.zip``: the algorithm
  and ``env_kwargs`` (``feature_groups`` among them) from ``args.yml``; its pickled
  ``vecnormalize.pkl`` is read only with ``LoadOptions(trust_pickle=True)``;
- any other SB3 ``.zip``: the algorithm told from the file, the feature groups from its
  observation's shape where one set fits (else ``LoadOptions(features=...)``).

No model file runs code when loaded (``train.model_files``).  Every policy
meets the same scenarios: episode ``i`` is reset with seed ``seed + i``, which fixes the
cup, the grasp, the sensor and the whole disturbance schedule.

The metrics of one episode (``EPISODE_COLUMNS``; NaN where a metric does not apply, e.g.
a reaction time in an episode without a slip) are computed from the environment's
ground truth (``info``) and its sensor stream; nothing here feeds back into the policy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from features import SLIP_THRESHOLD_D1SQ, haar_d1_energy_per_sample, slip_declarations
from features.streaming import StreamingMassEstimator
from features.stiffness import stiffness_from_settled_grasp

SAMPLE_RATE_HZ = 1000.0
REACTION_RISE_N = 0.25  # the motor force must rise this much above its level at the slip onset ...
REACTION_WINDOW_S = 0.3  # ... within this long to count as a reaction
DETECTION_WINDOW_S = 0.05  # a Haar declaration this long after an onset detects it
DETECTION_LEAD_S = 0.002  # ... or this much before it (the sensor can see the sliding run start before 20 um add up)
# The run's environment options that define what the policy observes and does; every
# other option (disturbances, rewards, duration) is the evaluator's, the same for all.
POLICY_ENV_KEYS = ("policy_period_ms", "fsr_history_ms", "max_added_force_n", "sensor_noise")

SCENARIO_COLUMNS = (
    "material",
    "mass_kg",
    "stiffness_n_per_m",
    "static_friction",
    "taper_deg",
    "desired_force_n",
    "disturbance",
    "n_impulses",
    "max_impulse_n",
    "pour_rate_kg_s",
)
# name: (unit, what it is, higher is better)
METRICS: dict[str, tuple[str, str, bool]] = {
    "dropped": ("", "the cup fell 20 mm through the grasp", False),
    "crushed": ("", "a pad pressed the wall beyond the material's crush force", False),
    "lost": ("", "the cup was dropped or crushed: what a user counts as a failure", False),
    "slip_distance_mm": ("mm", "distance the cup slid past the pads", False),
    "slip_events": ("", "true slip onsets (20 um of sliding after sticking)", False),
    "detection_latency_ms": ("ms", "true onset to the Haar d1^2 detector's declaration on the FSR stream, over the onsets detected", False),
    "detected_fraction": ("", "share of true slip onsets the detector declared within 50 ms", True),
    "reaction_time_ms": ("ms", f"true onset to the motor force rising {REACTION_RISE_N} N, over the onsets reacted to (human reflex: 60-90 ms)", False),
    "reacted_fraction": ("", f"share of true slip onsets followed by that rise within {int(REACTION_WINDOW_S * 1e3)} ms", True),
    "mean_grip_force_n": ("N", "grip force (the thumb's squeeze along the grasp axis) over the episode", False),
    "peak_grip_force_n": ("N", "largest grip force", False),
    "safety_margin": ("", "grip over the least force that holds the load, averaged over the episode (humans keep 1.3-1.4)", False),
    "grip_change_n": ("N", "mean |change| of the grip force from one policy step to the next (10 ms by default): how smooth the grip is", False),
    "effort_n": ("N", "mean |added force| the policy asked for", False),
    "episode_return": ("", "sum of rewards", True),
}
EPISODE_COLUMNS = ("policy", "scenario_seed", *SCENARIO_COLUMNS, *METRICS, "episode_steps")


class PolicyError(ValueError):
    """A policy that cannot be loaded, said in one line."""


@dataclass
class LoadedPolicy:
    name: str
    act: object  # (observation) -> action
    reset: object  # () -> None, at each episode start
    feature_groups: list[str] | None
    normalize: object | None  # (observation) -> normalised observation
    env_kwargs: dict = field(default_factory=dict)  # the run's own environment options


@dataclass(frozen=True)
class LoadOptions:
    """How trained policies are read (``python -m eval --features/--trust-pickle``)."""

    features: tuple[str, ...] | None = None  # the feature groups of a model without a prosgrasp config.yml
    trust_pickle: bool = False  # read a pickled vecnormalize.pkl (rl_zoo3's), which runs code


PRETRAINED = "pretrained"  # the shipped default policy, agents/pretrained/ppo_default


def pretrained_dir() -> Path:
    """The shipped default policy's folder (inside the installed ``agents`` package)."""
    import agents

    return Path(agents.__file__).parent / "pretrained" / "ppo_default"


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
    if spec == PRETRAINED:
        return _load_trained(pretrained_dir(), options, name=PRETRAINED)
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


def _zoo_run(folder: Path) -> Path | None:
    """The rl_zoo3 run folder's settings folder (``<env>/args.yml``), or None."""
    hits = sorted(p.parent for p in folder.glob("*/args.yml"))
    return hits[0] if hits else None


def _source(path: Path) -> _Source:
    if path.is_dir():
        settings = _zoo_run(path)
        if settings is not None:
            return _zoo_source(path, settings, None)
        model_path = path / "best_model.zip" if (path / "best_model.zip").exists() else path / "final_model.zip"
    else:
        model_path = path
    if not model_path.is_file():
        raise PolicyError(f"{model_path}: no such model file (pass a run folder of python -m train or rl_zoo3, a model .zip, pretrained, rule-based or zero)")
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

    try:
        config = yaml.safe_load((run_dir / "config.yml").read_text())
    except (OSError, yaml.YAMLError):
        raise PolicyError(f"{run_dir}/config.yml is unreadable: cannot tell the policy's feature groups") from None
    if not isinstance(config, dict):
        raise PolicyError(f"{run_dir}/config.yml is not a run configuration")
    if config.get("algo") not in ALGORITHMS:
        raise PolicyError(f"{run_dir}/config.yml names an unknown algo {config.get('algo')!r}")
    run_kwargs = dict(config.get("env_kwargs") or {})
    stats = None
    if config.get("normalize", True):
        name = "best_vecnormalize" if model_path.name == "best_model.zip" else "vecnormalize"
        npz, pkl = model_path.with_name(f"{name}.npz"), model_path.with_name(f"{name}.pkl")
        stats = pkl if pkl.exists() and not npz.exists() else npz
    return _Source(model_path, config["algo"], list(config.get("features", ["fsr_window"])), {k: v for k, v in run_kwargs.items() if k in POLICY_ENV_KEYS}, stats, dict(config.get("hyperparams") or {}))


def _zoo_source(folder: Path, settings: Path, model_path: Path | None) -> _Source:
    from train.algos import ALGORITHMS

    args = _read_zoo_yaml(settings / "args.yml")
    hyperparams = _read_zoo_yaml(settings / "config.yml") if (settings / "config.yml").exists() else {}
    if model_path is None:
        model_path = folder / "best_model.zip" if (folder / "best_model.zip").exists() else folder / f"{settings.name}.zip"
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
            env = gym.make(envs.ENV_ID, feature_groups=features, **source.env_kwargs)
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

    return LoadedPolicy(name or str(path), act, reset, features, normalize, source.env_kwargs)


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


@dataclass
class EpisodeTrace:
    """One episode's signals, for the report's figures."""

    fsr_n: np.ndarray  # sensor reading per sample (N)
    d1sq: np.ndarray  # the Haar detector's d1^2 per sample
    mass_estimate_kg: np.ndarray  # the streaming FFT estimate per sample (NaN before the first)
    step_time_s: np.ndarray  # end of each policy step (s)
    grip_force_n: np.ndarray  # true grip force at each step end (N)
    motor_force_n: np.ndarray  # motor force at each step end (N)
    holding_force_n: np.ndarray  # least force that holds the current load (N)
    slip_onsets_s: list[float]
    detections_s: list[float]
    disturbances: list[dict]
    true_mass_kg: float


def _scenario_columns(env, reset_info: dict) -> dict:
    cup = env.unwrapped.scenario.cup
    events = reset_info["disturbances"]
    impulses = [e for e in events if e["kind"] == "impulse"]
    pours = [e for e in events if e["kind"] == "pour"]
    return {
        "material": cup.material,
        "mass_kg": cup.mass_kg,
        "stiffness_n_per_m": cup.stiffness_n_per_m,
        "static_friction": cup.static_friction,
        "taper_deg": cup.taper_deg,
        "desired_force_n": reset_info["desired_force_n"],
        # "pour": liquid is poured in (knocks may come too); "impulse": knocks only.
        "disturbance": "pour" if pours else ("impulse" if impulses else "none"),
        "n_impulses": len(impulses),
        "max_impulse_n": max((e["peak_force_n"] for e in impulses), default=0.0),
        "pour_rate_kg_s": pours[0]["rate_kg_s"] if pours else 0.0,
    }


def _detection_latencies_ms(onsets_s, detections_s) -> list[float]:
    latencies = []
    for onset in onsets_s:
        hits = [t for t in detections_s if onset - DETECTION_LEAD_S <= t <= onset + DETECTION_WINDOW_S]
        if hits:
            latencies.append((hits[0] - onset) * 1e3)
    return latencies


def _reaction_times_ms(onsets_s, step_time_s, motor_force_n) -> list[float]:
    times = []
    for onset in onsets_s:
        before = np.flatnonzero(step_time_s <= onset + 1e-9)
        baseline = motor_force_n[before[-1]] if before.size else motor_force_n[0]
        after = np.flatnonzero((step_time_s > onset + 1e-9) & (step_time_s <= onset + REACTION_WINDOW_S) & (motor_force_n >= baseline + REACTION_RISE_N))
        if after.size:
            times.append((step_time_s[after[0]] - onset) * 1e3)
    return times


def _nan_mean(values) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def run_episodes(policy: LoadedPolicy, scenarios: str, seeds, *, env_kwargs=None, progress=None, trace_seeds=()) -> tuple[list[dict], dict[int, EpisodeTrace]]:
    """Per-episode metrics of ``policy`` on the scenario set ``scenarios`` for ``seeds``,
    and the traces of the episodes whose seed is in ``trace_seeds``.  ``env_kwargs`` are
    the evaluation's environment options (disturbances, rewards, duration), the same for
    every policy; the policy's own observation options come from its run."""
    import gymnasium as gym

    import envs

    env = gym.make(envs.ENV_ID, scenario=scenarios, feature_groups=policy.feature_groups, **{**(env_kwargs or {}), **policy.env_kwargs})
    base = env.unwrapped
    trace_seeds = set(int(s) for s in trace_seeds)
    rows, traces = [], {}
    for index, seed in enumerate(seeds):
        seed = int(seed)
        obs, info = env.reset(seed=seed)
        scenario = _scenario_columns(env, info)
        disturbances = info["disturbances"]
        policy.reset()
        keep = seed in trace_seeds
        settled = np.array(base.fsr_history_n)  # the sensor has been logging the settled grasp
        # k_e as the feature wrapper and the controller get it: the settled squeeze (the
        # motor's force; the tilted FSR also carries part of the weight) over the thumb's travel.
        settled_motor_n = base.sim.motor_force_n
        settled_thumb_mm = base.sim.thumb_position_m * 1e3  # the angle sensor
        stream = []  # the episode's FSR samples
        step_t, grip, motor, holding, added = [], [], [], [], []
        total = 0.0
        done = False
        while not done:
            x = policy.normalize(obs) if policy.normalize else obs
            obs, reward, terminated, truncated, info = env.step(policy.act(x))
            n = int(info["samples"])
            stream += base.fsr_history_n[base.fsr_history_ms - n :].tolist()
            step_t.append(info["time_s"])
            grip.append(info["grip_force_n"])
            motor.append(info["motor_force_n"])
            holding.append(info["holding_force_n"])
            added.append(abs(info["added_force_n"]))
            total += reward
            done = terminated or truncated
        # The Haar detector over the settled grasp and the episode, in its batch form; a
        # declaration is stamped at the end of its sample, when the reading exists.
        signal = np.concatenate([settled, stream])
        declared = slip_declarations(signal, SLIP_THRESHOLD_D1SQ, SAMPLE_RATE_HZ)
        detections = [(i - settled.size + 1) / SAMPLE_RATE_HZ for i in declared.tolist() if i >= settled.size]
        step_time = np.asarray(step_t)
        grip_n, motor_n, holding_n = np.asarray(grip), np.asarray(motor), np.asarray(holding)
        onsets = list(info["slip_onsets_s"])
        row = {"policy": policy.name, "scenario_seed": seed, **scenario}
        row.update(
            dropped=bool(info["dropped"]),
            crushed=bool(info["crushed"]),
            lost=bool(info["dropped"] or info["crushed"]),
            slip_distance_mm=info["slip_distance_m"] * 1e3,
            slip_events=len(onsets),
            detection_latency_ms=_nan_mean(latencies := _detection_latencies_ms(onsets, detections)),
            detected_fraction=len(latencies) / len(onsets) if onsets else math.nan,
            reaction_time_ms=_nan_mean(reactions := _reaction_times_ms(onsets, step_time, motor_n)),
            reacted_fraction=len(reactions) / len(onsets) if onsets else math.nan,
            mean_grip_force_n=float(grip_n.mean()),
            peak_grip_force_n=float(grip_n.max()),
            safety_margin=float(np.mean(grip_n / holding_n)),
            grip_change_n=float(np.mean(np.abs(np.diff(grip_n)))) if grip_n.size > 1 else math.nan,
            effort_n=float(np.mean(added)),
            episode_return=float(total),
            episode_steps=len(step_t),
        )
        rows.append(row)
        if keep:
            k_e = stiffness_from_settled_grasp(settled_motor_n, settled_thumb_mm, base.equivalent_stiffness_n_per_m, info["stiffness_n_per_m"])
            mass = StreamingMassEstimator(SAMPLE_RATE_HZ, k_e)
            estimates = []
            for value in signal.tolist():
                latest = mass.update(value)
                estimates.append(latest.mass_kg if latest is not None else math.nan)
            traces[seed] = EpisodeTrace(
                np.asarray(stream), haar_d1_energy_per_sample(signal)[settled.size :], np.asarray(estimates[settled.size :]), step_time, grip_n, motor_n, holding_n,
                onsets, detections, disturbances, float(info["true_mass_kg"]),
            )
        if progress:
            progress(index + 1, len(seeds), policy.name)
    env.close()
    return rows, traces


def _episodes_in_worker(args) -> list[dict]:
    spec, scenarios, seeds, env_kwargs, options = args
    rows, _ = run_episodes(load_policy(spec, options), scenarios, seeds, env_kwargs=env_kwargs)
    return rows


def run_episodes_parallel(spec: str, scenarios: str, seeds, workers: int, *, env_kwargs=None, options: LoadOptions = LoadOptions(), progress=None) -> list[dict]:
    """``run_episodes`` for the policy named ``spec``, the seeds split over ``workers``
    processes.  An episode depends only on its seed, so the rows equal the serial ones;
    this is the evaluator's batch path, worth it where Python per step dominates (the
    rule-based controller streams its estimators sample by sample)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    seeds = [int(s) for s in seeds]
    chunks = [chunk.tolist() for chunk in np.array_split(np.array(seeds), min(workers, len(seeds))) if chunk.size]
    rows: list[dict] = []
    with ProcessPoolExecutor(max_workers=len(chunks), mp_context=multiprocessing.get_context("spawn")) as pool:
        for chunk_rows in pool.map(_episodes_in_worker, [(spec, scenarios, chunk, env_kwargs, options) for chunk in chunks]):
            rows += chunk_rows
            if progress:
                progress(len(rows), len(seeds), spec)
    return rows
