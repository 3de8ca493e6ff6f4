"""Turn a ``TrainConfig`` into a trained, reproducible run folder; resume a killed one.

Run folder::

    config.yml        the resolved configuration (options over the YAML hyperparameters)
    run.json          command line, git commit, package versions, seeds, status, steps
    checkpoints/      step_<N>/ (model.zip, vecnormalize.npz, replay_buffer.npz, rng.json)
                      and LATEST, the name of the newest complete one
    best_model.zip    the best model of the periodic evaluation (with best_vecnormalize.npz)
    final_model.zip   the model at the end (with vecnormalize.npz)
    tb/               TensorBoard logs

A checkpoint is written into a temporary folder and renamed into place, and LATEST is
replaced atomically after it, so a crash or Ctrl-C never leaves a half-written "latest";
after Ctrl-C, run.json's ``steps`` are the last checkpoint's, where a resume starts.
Nothing is pickled: statistics and buffers are ``.npz``, RNG states JSON, and models are
loaded through ``train.model_files``, which never decodes the pickles SB3 puts in a zip.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import random
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from envs.cli import OutputError, git_commit, package_versions, stops_deferred, write_atomic, write_json_atomic
from train.algos import algo_class, default_policy
from train import model_files
from train.config import ENV_ID, RUN_KEYS, ConfigError, TrainConfig, build_policy_kwargs, check_finite_numbers, vecnormalize_kwargs

KEEP_CHECKPOINTS = 2  # the newest checkpoints kept on disk
STATUS_RUNNING, STATUS_DONE, STATUS_INTERRUPTED, STATUS_FAILED = "running", "done", "interrupted", "failed"


def seed_everything(seed: int, torch_threads: int) -> None:
    import torch

    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(torch_threads)


def make_vec_env(config: TrainConfig, scenario: str, n_envs: int, seed: int):
    """``n_envs`` monitored environments of the config's features in a ``DummyVecEnv``;
    ``scenario`` names one scenario set or several, comma-separated, dealt to the
    environments in turn (environment ``i`` takes set ``i mod len``), each with the config's
    ``env_kwargs`` and its set's ``scenario_env_kwargs`` over them."""
    import gymnasium as gym
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    import envs  # noqa: F401  (registers the env)
    from agents.load_ratio import with_base_policy

    sets = scenario.split(",")

    def make(rank: int):
        def thunk():
            name = sets[rank % len(sets)]
            kwargs = {**config.env_kwargs, **config.scenario_env_kwargs.get(name, {})}
            env = gym.make(ENV_ID, scenario=name, feature_groups=list(config.features), **kwargs)
            env = with_base_policy(env, config.base_policy)
            return Monitor(env, info_keywords=("dropped", "crushed", "slip_distance_m"))

        return thunk

    vec = DummyVecEnv([make(i) for i in range(n_envs)])
    vec.seed(seed)
    return vec


def _sb3_kwargs(config: TrainConfig, n_actions: int) -> dict:
    kwargs = {k: v for k, v in config.hyperparams.items() if k not in RUN_KEYS}
    check_finite_numbers(kwargs, "hyperparams")
    kwargs["policy_kwargs"] = build_policy_kwargs(kwargs.get("policy_kwargs"))
    noise = kwargs.pop("action_noise", None)
    if noise is not None:
        from stable_baselines3.common.noise import NormalActionNoise

        if not (isinstance(noise, dict) and noise.get("type") == "normal" and isinstance(noise.get("sigma"), (int, float))):
            raise ConfigError("hyperparams action_noise must be {type: normal, sigma: <number>}")
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n_actions), np.full(n_actions, float(noise["sigma"])))
    return kwargs


def new_model(config: TrainConfig, env, **options):
    """A fresh SB3 model of ``config`` on ``env``: its algorithm and hyperparameters, on the
    CPU (``options``: seed, tensorboard_log)."""
    kwargs = _sb3_kwargs(config, env.action_space.shape[0])
    policy = kwargs.pop("policy", default_policy(config.algo))
    return algo_class(config.algo)(policy, env, device="cpu", verbose=0, **options, **kwargs)


# What a model's weights and statistics mean: a run starts only from one that observes and acts alike.
INIT_MATCH = ("algo", "features", "base_policy", "normalize")


def init_source(config: TrainConfig) -> Path:
    """The final model of the run folder ``config.init_from``, checked against ``config``
    (``INIT_MATCH``); a ``ConfigError`` in one line where it is missing or differs."""
    source = Path(config.init_from)
    model = source / "final_model.zip"
    if not model.is_file():
        raise ConfigError(f"--init-from {source} holds no final_model.zip: pass a finished python -m train run folder")
    try:
        theirs = load_run_config(source)
    except ConfigError as exc:
        raise ConfigError(f"--init-from {source}: {str(exc).removeprefix(f'--resume {source} ')}") from None
    differs = [name for name in INIT_MATCH if getattr(theirs, name) != getattr(config, name)]
    if differs:
        said = "; ".join(f"{name} {getattr(theirs, name)!r}, not {getattr(config, name)!r}" for name in differs)
        raise ConfigError(f"--init-from {source} was trained with {said}: pass the same options")
    if config.normalize and not (source / "vecnormalize.npz").is_file():
        raise ConfigError(f"--init-from {source} holds no vecnormalize.npz beside its final_model.zip")
    return model


def start_from(model, vec_env, source: Path) -> None:
    """Give the fresh ``model`` the weights and optimiser state of the model file ``source``, and
    ``vec_env`` (a VecNormalize, if the run normalises) its statistics; read without pickles (SB3
    reads the ``.pth`` entries with ``weights_only``).  A network of another shape is a
    ``ConfigError``."""
    try:
        model.set_parameters(str(source), exact_match=True, device="cpu")
    except (RuntimeError, ValueError, KeyError) as exc:
        raise ConfigError(f"--init-from {source.parent}: its network does not fit this run's hyperparams ({_first_line(exc)})") from None
    if hasattr(vec_env, "obs_rms"):
        try:
            model_files.load_statistics(source.with_name("vecnormalize.npz"), vec_env)
        except model_files.UnsafeFileError as exc:
            raise ConfigError(f"--init-from {source.parent}: {exc}") from None


def check_buildable(config: TrainConfig) -> None:
    """Build the run's environment and SB3 model once and throw them away, so that a
    hyperparameter or environment keyword that SB3 or the environment refuses is a one-line
    ``ConfigError`` before a run folder exists (the run itself would only fail inside
    ``train``, leaving a folder that blocks the corrected command)."""
    try:
        env = make_vec_env(config, config.scenarios, config.n_envs, config.seed)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"env_kwargs: {_first_line(exc)}") from None
    try:
        model = new_model(config, env)
        if config.init_from:
            start_from(model, env, init_source(config))
    except ConfigError:  # the project's own checks of the hyperparameters: already one line
        raise
    except (TypeError, ValueError, AssertionError, KeyError, RuntimeError) as exc:  # RuntimeError: torch's, e.g. a negative layer size
        raise ConfigError(f"hyperparams of {config.algo}: {_first_line(exc)}") from None
    finally:
        env.close()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _rng_state() -> dict:
    import torch

    return model_files.rng_state_to_json(random.getstate(), np.random.get_state(), torch.get_rng_state())


def _set_rng_state(state: dict) -> None:
    import torch

    python_state, numpy_state, torch_state = model_files.rng_state_from_json(state)
    random.setstate(python_state)
    np.random.set_state(numpy_state)
    torch.set_rng_state(torch_state)


def save_checkpoint(run_dir: Path, model, vec_env) -> Path:
    """Write checkpoints/step_<N>/ through a temporary folder, then point LATEST at it; a
    write that fails (a full disk) removes the temporary folder and raises ``OutputError``."""
    root = run_dir / "checkpoints"
    name = f"step_{model.num_timesteps:09d}"
    tmp = root / f".{name}.tmp"
    try:
        root.mkdir(exist_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        model.save(tmp / "model.zip")
        if hasattr(vec_env, "obs_rms"):
            model_files.save_vecnormalize(vec_env, tmp / "vecnormalize.npz")
        if getattr(model, "replay_buffer", None) is not None:
            model_files.save_replay_buffer(model.replay_buffer, tmp / "replay_buffer.npz")
        state = {"rng": _rng_state(), "env_rng": [e.unwrapped.np_random.bit_generator.state for e in _base_envs(vec_env)]}
        (tmp / "rng.json").write_text(json.dumps(state))
        final = root / name
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(f"cannot write checkpoint {root / name}: {exc.strerror or exc}") from None
    write_atomic(root / "LATEST", lambda fh: fh.write(name))
    for old in sorted(p for p in root.glob("step_*") if p.name != name)[:-KEEP_CHECKPOINTS + 1 or None]:
        shutil.rmtree(old, ignore_errors=True)  # only after LATEST points at the new one
    return final


def _base_envs(vec_env):
    while hasattr(vec_env, "venv"):
        vec_env = vec_env.venv
    return vec_env.envs


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint ``LATEST`` names; if that one is gone or incomplete (a folder deleted
    by hand), the newest complete one, so that a resume never starts over beside
    checkpoints it could use.  None where there is none."""
    root = run_dir / "checkpoints"
    pointer = root / "LATEST"
    named = [root / pointer.read_text().strip()] if pointer.is_file() else []
    for path in named + sorted(root.glob("step_*"), reverse=True):
        if (path / "model.zip").is_file() and (path / "rng.json").is_file():
            return path
        if (path / "rng.pkl").is_file():
            raise ConfigError(f"checkpoint {path} is from prosgrasp before 0.3 (pickled rng.pkl, which runs code when read); it is not loaded: start a new run")
    return None


def _saved_steps(run_dir: Path) -> int:
    """The steps of the newest checkpoint on disk (0 without one)."""
    try:
        checkpoint = latest_checkpoint(run_dir)
    except ConfigError:
        return 0
    return int(checkpoint.name.split("_")[1]) if checkpoint is not None else 0


def _unloadable(checkpoint: Path, exc: Exception) -> ConfigError:
    # The file by its name in the checkpoint, so that a long path cannot cut the reason short.
    reason = str(exc).strip().replace(f"{checkpoint}{os.sep}", "")[:120]
    return ConfigError(f"checkpoint {checkpoint} cannot be loaded ({type(exc).__name__}: {reason}); delete that folder to resume from the one before it")


class _Callbacks:
    """Builds the SB3 callbacks: progress bar, info logging, evaluation, checkpoints."""

    @staticmethod
    def build(config: TrainConfig, run_dir: Path, train_env, eval_env, total_timesteps: int, start_timesteps: int, progress: bool):
        from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback

        class ProgressBar(BaseCallback):
            """Steps, fps and the latest mean episode return."""

            def _on_training_start(self) -> None:
                from tqdm import tqdm

                self._start = time.perf_counter()
                self._start_steps = self.model.num_timesteps
                self.bar = tqdm(total=total_timesteps, initial=start_timesteps, unit="step", disable=not progress, dynamic_ncols=True, file=sys.stderr)

            def _on_step(self) -> bool:
                self.bar.update(self.training_env.num_envs)
                if self.n_calls % 50 == 0:
                    elapsed = max(1e-9, time.perf_counter() - self._start)
                    fps = (self.model.num_timesteps - self._start_steps) / elapsed
                    returns = [ep["r"] for ep in self.model.ep_info_buffer]
                    self.bar.set_postfix(fps=f"{fps:.0f}", mean_return=f"{np.mean(returns):.2f}" if returns else "-")
                return True

            def _on_training_end(self) -> None:
                self.bar.close()

        class InfoLogger(BaseCallback):
            """Reward terms, grip force, and slip/drop/crush rates to TensorBoard."""

            def _on_training_start(self) -> None:
                self._sums: dict[str, float] = {}
                self._count = 0
                self._episodes = {"dropped": 0, "crushed": 0, "slipped": 0, "n": 0}

            def _on_step(self) -> bool:
                for info, done in zip(self.locals["infos"], self.locals["dones"]):
                    self._count += 1
                    for key, value in info.items():
                        if key.startswith("reward_") or key == "grip_force_n":
                            self._sums[key] = self._sums.get(key, 0.0) + float(value)
                    if done:
                        self._episodes["n"] += 1
                        self._episodes["dropped"] += bool(info.get("dropped"))
                        self._episodes["crushed"] += bool(info.get("crushed"))
                        self._episodes["slipped"] += info.get("slip_onset_s") is not None
                if self._count >= 1000:
                    for key, total in self._sums.items():
                        self.logger.record(f"grasp/{key}", total / self._count)
                    if self._episodes["n"]:
                        for key in ("dropped", "crushed", "slipped"):
                            self.logger.record(f"grasp/{key}_rate", self._episodes[key] / self._episodes["n"])
                    self._sums, self._count = {}, 0
                    self._episodes = {"dropped": 0, "crushed": 0, "slipped": 0, "n": 0}
                return True

        class Checkpoint(BaseCallback):
            def __init__(self) -> None:
                super().__init__()
                self._next = (start_timesteps // config.checkpoint_freq + 1) * config.checkpoint_freq

            def _on_step(self) -> bool:
                if self.model.num_timesteps >= self._next:
                    save_checkpoint(run_dir, self.model, self.training_env)
                    _update_run_json(run_dir, steps=self.model.num_timesteps)
                    self._next += config.checkpoint_freq
                return True

        class SaveNormalizationOnBest(BaseCallback):
            """The best model's observation statistics, saved beside it."""

            def _on_step(self) -> bool:
                vec = self.model.get_vec_normalize_env()
                if vec is not None:
                    model_files.save_vecnormalize(vec, run_dir / "best" / "best_vecnormalize.npz")
                return True

        callbacks = [ProgressBar(), InfoLogger(), Checkpoint()]
        if config.eval_freq > 0:
            callbacks.append(
                EvalCallback(
                    eval_env,
                    callback_on_new_best=SaveNormalizationOnBest(),
                    n_eval_episodes=config.eval_episodes,
                    eval_freq=max(1, config.eval_freq // train_env.num_envs),
                    best_model_save_path=str(run_dir / "best"),
                    log_path=str(run_dir / "eval"),
                    deterministic=True,
                    verbose=0,
                )
            )
        return CallbackList(callbacks)


def _update_run_json(run_dir: Path, **changes) -> None:
    path = run_dir / "run.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data.update(changes)
    write_json_atomic(path, data)


def check_run_dir_free(run_dir: Path) -> None:
    if (run_dir / "config.yml").exists():
        raise ConfigError(f"--out {run_dir} already holds a run; pass --resume {run_dir} to continue it, or choose another --out")


def prepare_run_dir(run_dir: Path, config: TrainConfig, argv: list[str]) -> None:
    check_run_dir_free(run_dir)
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"cannot create --out {run_dir}: {exc.strerror}") from None
    text = yaml.safe_dump(config.to_dict(), sort_keys=False)
    write_atomic(run_dir / "config.yml", lambda fh: fh.write(text))
    write_json_atomic(
        run_dir / "run.json",
        {
            "command": " ".join(["python -m train", *argv]),
            "git_commit": git_commit(),
            "python": platform.python_version(),
            "packages": package_versions(("prosgrasp", "stable-baselines3", "sb3-contrib", "torch", "gymnasium", "mujoco", "numpy", "numba", "pywavelets")),
            "seed": config.seed,
            "status": STATUS_RUNNING,
            "steps": 0,
        },
    )


def load_run_config(run_dir: Path) -> TrainConfig:
    path = run_dir / "config.yml"
    try:
        data = yaml.safe_load(path.read_text())
    except OSError:
        raise ConfigError(f"--resume {run_dir} holds no run (no config.yml)") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path} is not valid YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path} is not a run configuration (a mapping of TrainConfig's fields)")
    return TrainConfig.from_dict(data).validate()


def train(config: TrainConfig, run_dir: Path, *, resume: bool = False, progress: bool = True) -> dict:
    """Train (or continue) the run in ``run_dir``; returns run.json's content."""
    from stable_baselines3.common.vec_env import VecNormalize

    seed_everything(config.seed, config.torch_threads)
    algo_cls = algo_class(config.algo)
    train_env = make_vec_env(config, config.scenarios, config.n_envs, config.seed)
    eval_env = make_vec_env(config, config.eval_scenarios, 1, config.seed + 10_000)
    checkpoint = latest_checkpoint(run_dir) if resume else None
    if config.normalize:
        if checkpoint is not None and (checkpoint / "vecnormalize.npz").exists():
            try:
                train_env = model_files.load_vecnormalize(checkpoint / "vecnormalize.npz", train_env)
            except model_files.UnsafeFileError as exc:
                raise _unloadable(checkpoint, exc) from None
        else:
            gamma = config.hyperparams.get("gamma", 0.99)  # SB3's default for every algorithm
            train_env = VecNormalize(train_env, **vecnormalize_kwargs(config.normalize, gamma))
        eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, training=False)
    start_steps = 0
    if checkpoint is not None:
        try:
            model = model_files.load_model(algo_cls, checkpoint / "model.zip", env=train_env, hyperparams=config.hyperparams, tensorboard_log=str(run_dir / "tb"))
            kwargs = _sb3_kwargs(config, train_env.action_space.shape[0])
            if "action_noise" in kwargs:
                model.action_noise = kwargs["action_noise"]
            if getattr(model, "replay_buffer", None) is not None and (checkpoint / "replay_buffer.npz").exists():
                model_files.load_replay_buffer(model.replay_buffer, checkpoint / "replay_buffer.npz")
            saved = json.loads((checkpoint / "rng.json").read_text())
            _set_rng_state(saved["rng"])
            for env, state in zip(_base_envs(train_env), saved["env_rng"]):
                env.unwrapped.np_random.bit_generator.state = state
        except Exception as exc:  # a damaged zip or pickle raises many kinds
            raise _unloadable(checkpoint, exc) from None
        start_steps = model.num_timesteps
    else:
        model = new_model(config, train_env, seed=config.seed, tensorboard_log=str(run_dir / "tb"))
        if config.init_from:  # again on a resume before the first checkpoint
            source = init_source(config)
            start_from(model, train_env, source)
            _update_run_json(run_dir, init_from={"path": str(source.resolve()), "model_sha256": hashlib.sha256(source.read_bytes()).hexdigest()})
        # Saved inside every model file, so an evaluator can tell a model from another
        # feature set even where the observation sizes agree.
        model.prosgrasp_features = list(config.features)
    remaining = config.timesteps - start_steps
    _update_run_json(run_dir, status=STATUS_RUNNING, resumed_from=start_steps if resume else None)
    callbacks = _Callbacks.build(config, run_dir, train_env, eval_env, config.timesteps, start_steps, progress)
    started = time.perf_counter()
    status = STATUS_DONE
    try:
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=callbacks, reset_num_timesteps=checkpoint is None, tb_log_name=config.algo, progress_bar=False)
    except KeyboardInterrupt:
        status = STATUS_INTERRUPTED
    except Exception:
        try:
            _update_run_json(run_dir, status=STATUS_FAILED, steps=_saved_steps(run_dir))
        except OSError:  # the disk that failed the run may refuse the record too
            pass
        raise
    # A second Ctrl-C or SIGTERM waits until the run's files and record are written, so that
    # run.json never stays "running" for a run that has stopped.
    with stops_deferred():
        elapsed = time.perf_counter() - started
        fps = (model.num_timesteps - start_steps) / elapsed if elapsed > 0 else None
        if status == STATUS_DONE:
            model.save(run_dir / "final_model.zip")
            if config.normalize:
                model_files.save_vecnormalize(train_env, run_dir / "vecnormalize.npz")
            save_checkpoint(run_dir, model, train_env)
            for name in ("best_model.zip", "best_vecnormalize.npz"):
                if (run_dir / "best" / name).exists():
                    shutil.copyfile(run_dir / "best" / name, run_dir / name)
        # A resume with nothing left to train measures no speed: keep the one recorded.
        speed = {"train_steps_per_s": fps} if model.num_timesteps > start_steps else {}
        # What is on disk is what a resume starts from: after Ctrl-C, the last checkpoint's steps.
        steps = model.num_timesteps if status == STATUS_DONE else _saved_steps(run_dir)
        _update_run_json(run_dir, status=status, steps=steps, **speed)
    train_env.close()
    eval_env.close()
    return json.loads((run_dir / "run.json").read_text())
