"""Sweep a grid of training runs, evaluate each, and write one ablation report.

    python -m train.sweep train/sweeps/ablation.yml --out results/ablation [--workers 2]
    python -m train.sweep train/sweeps/ablation.yml --out results/ablation --backend ray [--address auto]
    python -m train.sweep train/sweeps/ablation.yml --out /tmp/quick --quick

The grid is feature sets x algorithms x seeds x training scenario sets (the config's
``SweepConfig`` fields).  Each trial is a full ``python -m train`` run folder followed by
the evaluator (``eval.evaluate``) on the evaluation scenarios; the rule-based controller
is evaluated once on the same scenarios as the sweep's external baseline.  The report
compares every feature set with the baseline feature set, paired by training seed and
scenario.

Resumable: re-running the same command skips finished trials and restarts failed or
killed ones from their last checkpoint.  A trial that crashes is recorded as failed with
its error (``trials/<id>/error.log`` holds the traceback) and the others go on; the
report lists it.  So does a finished trial whose evaluation is damaged (a truncated
``episodes.csv``: ``train.sweep_report.evaluation_problem``): it is refused, not reported,
and the next run evaluates it again.  A worker imports the training and evaluation code as
it reaches them, so the sweep notes the packages' code files as it starts
(``envs.cli.source_files``), and a trial that finds one added, removed or edited before its
training or its evaluation fails, to resume when the sweep is run again.  ``--backend ray``
runs one Ray Tune trial per grid point (the sweep folder must be on a filesystem every node
sees, and the same prosgrasp installed on each); without ``--address`` it starts a Ray
instance that listens on 127.0.0.1 only.

The sweep's folder is ``--out``, else ``runs/sweeps/<name>`` with the name cleaned as the
trial ids are (``clean_id``: ``name: ../../x`` is the folder ``runs/sweeps/_.._x``).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from envs.cli import USAGE_ERROR, ArgumentParser, OutputError, OutputFolder, changed_source, error, json_safe, run_command, safe_name, source_files, worker_pool, write_atomic, write_json_atomic
from envs.scenarios import SCENARIO_SETS
from features.observations import validate_feature_groups
from train.config import ALGOS, RUN_KEYS, ConfigError, TrainConfig, load_hyperparams, read_yaml

SWEEPS_DIR = Path(__file__).with_name("sweeps")
STATUS_DONE, STATUS_FAILED = "done", "failed"


@dataclass
class SweepConfig:
    """A sweep: the grid, the budgets and the evaluation (the YAML file's keys)."""

    name: str = "sweep"
    """the sweep's name, used in the report; its folder is runs/sweeps/<name> cleaned as trial ids are (clean_id)."""
    feature_sets: dict = field(default_factory=lambda: {"fsr_window": ["fsr_window"]})
    """name -> list of feature groups (features.FEATURE_GROUPS)."""
    baseline_feature_set: str = "fsr_window"
    """the feature set every other one is compared with."""
    algos: list = field(default_factory=lambda: ["ppo"])
    """SB3 algorithms (train.algos.ALGOS: ppo, sac, td3, recurrent_ppo, tqc, crossq)."""
    seeds: list = field(default_factory=lambda: [0])
    """training seeds; each trains a separate run."""
    scenario_sets: list = field(default_factory=lambda: ["train"])
    """scenario sets to train on; an entry "train,stress" deals both to the training envs in turn."""
    timesteps: dict = field(default_factory=lambda: {"ppo": 100_000})
    """algo -> environment steps per run."""
    hyperparams: dict = field(default_factory=dict)
    """algo -> overrides of train/hyperparams/<algo>.yml."""
    env_kwargs: dict = field(default_factory=dict)
    """extra ProstheticGrasp-v1 keyword arguments for training and evaluation."""
    scenario_env_kwargs: dict = field(default_factory=dict)
    """scenario set -> keyword arguments its environments take over env_kwargs, in training (as python -m train --env-kwargs SET:KEY=VALUE) and in the evaluation if it evaluates on that set."""
    train_eval_freq: int = 0
    """periodic evaluation on val during training (0: none; the final model is evaluated)."""
    checkpoint_freq: int = 10_000
    """checkpoint every this many steps, so a killed trial resumes near where it stopped."""
    eval_scenarios: str = "heldout"
    """scenario set of the evaluation after training."""
    eval_episodes: int = 50
    """evaluation episodes per trial (the same scenario seeds for every trial)."""
    eval_seed: int = 1_000_000
    """first evaluation scenario seed."""
    quick: dict = field(default_factory=dict)
    """overrides applied by --quick (any of the keys above)."""

    @classmethod
    def load(cls, path: Path, *, quick: bool = False) -> "SweepConfig":
        data = read_yaml(path, "sweep config ")
        if not isinstance(data, dict):
            raise ConfigError(f"{path} must be a mapping of sweep settings")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"{path}: unknown keys {', '.join(unknown)} (allowed: {', '.join(sorted(known))})")
        if not isinstance(data.get("quick") or {}, dict):
            raise ConfigError(f"{path}: quick must be a mapping of sweep settings, got {data['quick']!r}")
        if quick:
            overrides = data.get("quick") or {}
            bad = sorted(set(overrides) - known)
            if bad:
                raise ConfigError(f"{path}: quick has unknown keys {', '.join(bad)}")
            for key, value in overrides.items():
                data[key] = value if key == "feature_sets" else _merged(data.get(key), value)
        return cls(**data).validate(path)

    def validate(self, path: Path) -> "SweepConfig":
        where = str(path)
        for key, kind in (("name", str), ("feature_sets", dict), ("baseline_feature_set", str), ("algos", list), ("seeds", list), ("scenario_sets", list), ("timesteps", dict), ("hyperparams", dict), ("env_kwargs", dict), ("scenario_env_kwargs", dict), ("eval_scenarios", str)):
            if not isinstance(getattr(self, key), kind):
                raise ConfigError(f"{where}: {key} must be a {'mapping' if kind is dict else kind.__name__ if kind is str else 'list'}, got {getattr(self, key)!r}")
        for algo, overrides in self.hyperparams.items():
            if not isinstance(overrides, dict):
                raise ConfigError(f"{where}: hyperparams.{algo} must be a mapping of SB3 arguments, got {overrides!r}")
        if not isinstance(self.feature_sets, dict) or not self.feature_sets:
            raise ConfigError(f"{where}: feature_sets must map names to lists of feature groups")
        for name, groups in self.feature_sets.items():
            try:
                self.feature_sets[name] = list(validate_feature_groups(groups))
            except ValueError as exc:
                raise ConfigError(f"{where}: feature set {name!r}: {exc}") from None
        if self.baseline_feature_set not in self.feature_sets:
            raise ConfigError(f"{where}: baseline_feature_set {self.baseline_feature_set!r} is not one of the feature_sets ({', '.join(self.feature_sets)})")
        for algo in self.algos:
            if algo not in ALGOS:
                raise ConfigError(f"{where}: algos must be among {', '.join(ALGOS)}, got {algo!r}")
            if not isinstance(self.timesteps.get(algo), int) or self.timesteps[algo] < 1:
                raise ConfigError(f"{where}: timesteps must give a positive integer for {algo}")
        for s in self.scenario_sets:
            # An entry may deal several sets to the training envs, as --scenarios does.
            if not isinstance(s, str) or not all(name in SCENARIO_SETS for name in s.split(",")):
                raise ConfigError(f"{where}: scenario_sets must be among {', '.join(sorted(SCENARIO_SETS))} (or comma-separated several), got {s!r}")
        trained_on = {name for entry in self.scenario_sets for name in entry.split(",")}
        for name, kwargs in self.scenario_env_kwargs.items():
            if name not in trained_on:
                raise ConfigError(f"{where}: scenario_env_kwargs names {name!r}, which no scenario_sets entry trains on ({', '.join(self.scenario_sets)})")
            if not isinstance(kwargs, dict) or not all(isinstance(k, str) for k in kwargs):
                raise ConfigError(f"{where}: scenario_env_kwargs.{name} must be a mapping of the environment's keyword arguments, got {kwargs!r}")
        if self.eval_scenarios not in SCENARIO_SETS:
            raise ConfigError(f"{where}: eval_scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {self.eval_scenarios!r}")
        if not self.seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in self.seeds) or len(set(self.seeds)) != len(self.seeds):
            raise ConfigError(f"{where}: seeds must be distinct integers >= 0, got {self.seeds!r}")
        for key, low in (("eval_episodes", 1), ("checkpoint_freq", 1), ("train_eval_freq", 0), ("eval_seed", 0)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ConfigError(f"{where}: {key} must be an integer >= {low}, got {value!r}")
        ids = [t["id"] for t in self.trials()]
        if len(set(ids)) != len(ids):
            raise ConfigError(f"{where}: feature set names {list(self.feature_sets)} give clashing trial folders; use letters, digits, + and _")
        return self

    def trials(self) -> list[dict]:
        """The grid, one dict per trial, in a fixed order."""
        out = []
        for (fs, groups), algo, scenarios, seed in itertools.product(self.feature_sets.items(), self.algos, self.scenario_sets, self.seeds):
            trial_id = safe_name(f"{fs.replace('+', 'plus_')}-{algo}-{scenarios}-s{seed}")
            out.append({"id": trial_id, "feature_set": fs, "features": groups, "algo": algo, "scenarios": scenarios, "seed": seed})
        return out

    def eval_env_kwargs(self) -> dict:
        """The evaluation's environment keyword arguments: ``env_kwargs`` and, where it evaluates
        on a set with its own, that set's over them (as ``python -m train``'s periodic evaluation)."""
        return {**self.env_kwargs, **self.scenario_env_kwargs.get(self.eval_scenarios, {})}

    def train_config(self, trial: dict) -> TrainConfig:
        hyper = load_hyperparams(trial["algo"])
        hyper.update(self.hyperparams.get(trial["algo"], {}))
        return TrainConfig(
            algo=trial["algo"],
            features=tuple(trial["features"]),
            scenarios=trial["scenarios"],
            timesteps=int(self.timesteps[trial["algo"]]),
            seed=int(trial["seed"]),
            n_envs=int(hyper.get("n_envs", 1)),
            normalize=hyper.get("normalize", True),
            eval_freq=int(self.train_eval_freq),
            checkpoint_freq=int(self.checkpoint_freq),
            env_kwargs=dict(self.env_kwargs),
            # Only the sets this trial trains on: TrainConfig refuses the others.
            scenario_env_kwargs={name: dict(kw) for name, kw in self.scenario_env_kwargs.items() if name in trial["scenarios"].split(",")},
            hyperparams={k: v for k, v in hyper.items() if k not in RUN_KEYS},
        ).validate()


def _merged(base, override):
    """``override`` over ``base``, mappings merged at every depth (quick budgets change single
    hyperparameters and keep the rest)."""
    if isinstance(base, dict) and isinstance(override, dict):
        return {**base, **{k: _merged(base.get(k), v) for k, v in override.items()}}
    return override


# -- one trial --------------------------------------------------------------------------


class SourceChanged(RuntimeError):
    """The project's code on disk is not what the sweep started with."""


def _check_source(source: dict | None, sweep_dir: str) -> None:
    # A worker imports training and evaluation code as it reaches them, so an edit made while
    # a sweep runs would reach some trials (or half of one) and not others.
    changed = None if source is None else changed_source(source, skip=Path(sweep_dir))
    if changed is not None:
        raise SourceChanged(f"{changed} changed since the sweep started; the same command, run again, resumes this trial with the code as it is then")


def run_trial(trial: dict, sweep_dir: str, config: SweepConfig, source: dict | None = None) -> dict:
    """Train and evaluate one grid point (or skip it if done); never raises.

    ``source`` is :func:`envs.cli.source_files` as the sweep started: where the code on disk
    differs before the training or the evaluation, the trial fails and is kept to resume."""
    from train.run import latest_checkpoint, prepare_run_dir, train

    folder = Path(sweep_dir) / "trials" / trial["id"]
    folder.mkdir(parents=True, exist_ok=True)
    result_path = folder / "result.json"
    previous = _read_result(result_path)
    if previous.get("status") == STATUS_DONE:
        from train.sweep_report import evaluation_problem

        problem = evaluation_problem(folder / "eval" / "episodes.csv", config)
        if problem is None:
            return previous
        # Refused, not reported: recorded as failed, so the next run evaluates it again (its
        # training is done and is kept).
        result = {**trial, "status": STATUS_FAILED, "error": f"damaged evaluation: {problem}; the next run of the sweep evaluates it again", "seconds": previous.get("seconds")}
        write_json_atomic(result_path, json_safe(result))
        return result
    started = time.perf_counter()
    run_dir = folder / "run"
    try:
        _check_source(source, sweep_dir)
        train_config = config.train_config(trial)
        status = json.loads((run_dir / "run.json").read_text()).get("status") if (run_dir / "run.json").exists() else None
        if status != "done":
            resume = (run_dir / "config.yml").exists() and latest_checkpoint(run_dir) is not None
            if not resume and run_dir.exists():
                import shutil

                shutil.rmtree(run_dir)  # killed before its first checkpoint: start over
            if not resume:
                prepare_run_dir(run_dir, train_config, ["--sweep-trial", trial["id"]])
            outcome = train(train_config, run_dir, resume=resume, progress=False)
            if outcome["status"] != "done":
                raise RuntimeError(f"training stopped with status {outcome['status']}")
        _check_source(source, sweep_dir)
        from eval.evaluate import evaluate

        evaluation = evaluate(
            [str(run_dir)], scenarios=config.eval_scenarios, episodes=config.eval_episodes, seed=config.eval_seed,
            out=folder / "eval", figures=False, env_kwargs=config.eval_env_kwargs(), command=f"sweep trial {trial['id']}",
        )
        if evaluation.failures:
            raise RuntimeError(next(iter(evaluation.failures.values())))
        result = {**trial, "status": STATUS_DONE, "summary": evaluation.summaries[str(run_dir)], "seconds": time.perf_counter() - started}
    except Exception as exc:  # a crashing trial must not stop the sweep
        (folder / "error.log").write_text(traceback.format_exc())
        message = f"{type(exc).__name__}: {exc}".splitlines()[0]
        result = {**trial, "status": STATUS_FAILED, "error": message, "seconds": time.perf_counter() - started}
    write_json_atomic(result_path, json_safe(result))
    return result


def _trial_in_subprocess(args):
    return run_trial(*args)


# -- backends ---------------------------------------------------------------------------


def run_local(trials: list[dict], sweep_dir: Path, config: SweepConfig, workers: int, progress: bool, source: dict | None = None) -> list[dict]:
    """Trials in ``workers`` processes (spawned: each has its own MuJoCo, numba and torch)."""
    from concurrent.futures import as_completed

    from tqdm import tqdm

    results = []
    bar = tqdm(total=len(trials), desc=config.name, unit="trial", disable=not progress)
    with worker_pool(workers) as pool:
        futures = {pool.submit(_trial_in_subprocess, (t, str(sweep_dir), config, source)): t for t in trials}
        for future in as_completed(futures):
            trial = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # a worker died hard (OOM kill, segfault): the pool is broken
                path = sweep_dir / "trials" / trial["id"] / "result.json"
                previous = _read_result(path)
                if previous.get("status") == STATUS_DONE:
                    result = previous  # finished before the pool broke: keep it
                else:
                    result = {**trial, "status": STATUS_FAILED, "error": f"worker process died ({type(exc).__name__}); re-run the sweep to resume this trial from its checkpoint"}
                    path.parent.mkdir(parents=True, exist_ok=True)
                    write_json_atomic(path, result)
            results.append(result)
            bar.set_postfix(failed=sum(r["status"] == STATUS_FAILED for r in results))
            bar.update()
    bar.close()
    return results


def _ray_trainable(tune_config, sweep_dir=None, config=None, source=None):
    from ray import tune

    result = run_trial(tune_config["trial"], sweep_dir, config, source)
    summary = result.get("summary") or {}
    tune.report({"done": result["status"] == STATUS_DONE, "episode_return": summary.get("episode_return"), "drop_rate": summary.get("dropped")})


LOOPBACK = "127.0.0.1"


def init_ray(workers: int, address: str | None) -> list[str]:
    """Connect to the Ray cluster at ``address``, or start a local instance that listens on
    127.0.0.1 only; returns the nodes' addresses.

    A local Ray binds its servers to the node's address, and on Linux that is the machine's
    network address (every interface), where anyone who reaches it can run code in the
    sweep's workers.  ``_node_ip_address="127.0.0.1"`` (``ray.init``'s documented option) is
    not enough in Ray 2.6x: ray.init turns a loopback address back into the network one
    unless Ray runs in its single-machine mode, which RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 selects
    (the default on Windows and macOS; read when ray is imported).  The nodes' addresses are
    checked after the start, and a local instance elsewhere than 127.0.0.1 is refused."""
    if not address:
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    try:
        import ray
    except ImportError:
        raise ConfigError("--backend ray needs Ray: pip install 'prosgrasp[ray]'") from None
    os.environ.setdefault("RAY_DISABLE_USAGE_STATS", "1")
    if address:
        ray.init(address=address, log_to_driver=False, ignore_reinit_error=True)
    else:
        # address="local": a new instance, never one that RAY_ADDRESS names.
        ray.init(address="local", num_cpus=workers, include_dashboard=False, _node_ip_address=LOOPBACK, log_to_driver=False, ignore_reinit_error=True)
    nodes = sorted({str(n.get("NodeManagerAddress")) for n in ray.nodes() if n.get("Alive", True)})
    if not address and nodes != [LOOPBACK]:
        ray.shutdown()
        raise ConfigError(f"the local Ray instance listens on {', '.join(nodes)}, not only {LOOPBACK} (was ray imported before the sweep set RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0?); pass --address of a cluster you started")
    return nodes


def run_ray(trials: list[dict], sweep_dir: Path, config: SweepConfig, workers: int, address: str | None, source: dict | None = None) -> list[dict]:
    """One Ray Tune trial per grid point, one CPU each, results read back from the trial folders."""
    nodes = init_ray(workers, address)
    import ray
    from ray import tune

    print(f"ray: {'cluster at ' + address if address else 'local instance'}, nodes {', '.join(nodes)}")
    try:
        trainable = tune.with_resources(tune.with_parameters(_ray_trainable, sweep_dir=str(sweep_dir.resolve()), config=config, source=source), {"cpu": 1})
        tuner = tune.Tuner(
            trainable,
            param_space={"trial": tune.grid_search(trials)},
            tune_config=tune.TuneConfig(max_concurrent_trials=workers),
            run_config=tune.RunConfig(storage_path=str((sweep_dir / "ray_results").resolve()), name=safe_name(config.name), verbose=0),
        )
        grid = tuner.fit()
        errors = {r.config["trial"]["id"]: r.error for r in grid if r.error is not None}
    finally:
        ray.shutdown()
    results = []
    for trial in trials:
        path = sweep_dir / "trials" / trial["id"] / "result.json"
        if path.exists():
            results.append(json.loads(path.read_text()))
        else:
            results.append({**trial, "status": STATUS_FAILED, "error": f"ray trial failed: {errors.get(trial['id'])}"})
    return results


# -- main -------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = ArgumentParser(prog="python -m train.sweep", description=__doc__.split("\n\n")[0], epilog="Exit status: 0 every trial done, 1 some failed (the report is written), 2 bad options, 130 stopped by Ctrl-C or SIGTERM (local backend; the same command resumes).")
    p.add_argument("config", type=Path, help=f"sweep YAML (SweepConfig's keys); shipped: {', '.join(sorted('train/sweeps/' + f.name for f in SWEEPS_DIR.glob('*.yml')))}")
    p.add_argument("--out", type=Path, default=None, help="sweep folder; None means runs/sweeps/<the config's name>")
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="local processes, or Ray Tune")
    p.add_argument("--address", default=None, help="an existing Ray cluster's address (ray backend; default: start a local one)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="trials run at once (with --address, set it to the cluster's CPUs)")
    p.add_argument("--quick", action="store_true", help="the config's quick budgets: the whole pipeline in under a minute")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.workers < 1:
        return error(f"--workers must be >= 1, got {args.workers}")
    if args.address and args.backend != "ray":
        return error("--address is for --backend ray")
    try:
        config = SweepConfig.load(args.config, quick=args.quick)
        trials = config.trials()
        from train.run import check_buildable

        # Every trial's configuration is checked, and each kind of model built once, before
        # sweep.yml is written: a key SB3 or the environment refuses would otherwise fail
        # every trial and record a sweep that the corrected config may not reuse.
        built = set()
        for trial in trials:
            train_config = config.train_config(trial)
            kind = (trial["algo"], tuple(trial["features"]))
            if kind not in built:
                check_buildable(train_config)
                built.add(kind)
    except ConfigError as exc:
        return error(str(exc) if str(args.config) in str(exc) else f"{args.config}: {exc}")
    sweep_dir = args.out or Path("runs") / "sweeps" / safe_name(config.name)  # a name is no path: ../x stays in runs/sweeps
    folder = OutputFolder.claim(sweep_dir, "python -m train.sweep", record="sweep.yml")  # locked until the sweep ends
    if folder is None:
        return USAGE_ERROR
    with folder:
        try:
            return _run_sweep(args, argv, config, trials, sweep_dir)
        except OutputError as exc:
            error(str(exc))
            return 1


def _recorded_settings(path: Path):
    """A folder's ``sweep.yml`` as settings, a key it lacks at its default: a sweep recorded
    before that setting existed ran as its default does, so it resumes."""
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict):
        return data
    defaults = dataclasses.asdict(SweepConfig())
    return {**{k: v for k, v in defaults.items() if k not in data}, **data}


def _run_sweep(args, argv, config, trials, sweep_dir) -> int:
    recorded = sweep_dir / "sweep.yml"
    resolved = yaml.safe_dump(dataclasses.asdict(config), sort_keys=False)
    if recorded.exists() and _recorded_settings(recorded) != yaml.safe_load(resolved):
        return error(f"{sweep_dir} holds a different sweep (its sweep.yml differs from {args.config}{' with --quick' if args.quick else ''}); choose another --out")
    write_atomic(recorded, lambda fh: fh.write(resolved))
    done = sum(1 for t in trials if _is_done(sweep_dir, t))
    print(f"{config.name}: {len(trials)} trials ({done} already done), {args.backend} backend, {args.workers} workers, into {sweep_dir}")
    from train.sweep_report import DamagedEvaluation, evaluate_baseline, write_report

    source = source_files(skip=sweep_dir)  # before the baseline, which imports the evaluator
    evaluate_baseline(sweep_dir, config)
    try:
        if args.backend == "ray":
            results = run_ray(trials, sweep_dir, config, args.workers, args.address, source)
        else:
            results = run_local(trials, sweep_dir, config, args.workers, not args.no_progress, source)
    except ConfigError as exc:
        return error(str(exc))
    except KeyboardInterrupt:
        print(f"\ninterrupted: the same command resumes (finished trials are skipped, the others resume from their checkpoints in {sweep_dir}/trials)", file=sys.stderr)
        return 130
    order = {t["id"]: i for i, t in enumerate(trials)}
    results.sort(key=lambda r: order[r["id"]])
    try:
        # It refuses a done trial whose evaluation is damaged: that result becomes failed.
        write_report(sweep_dir, config, results, command="python -m train.sweep " + " ".join(argv))
    except DamagedEvaluation as exc:
        error(str(exc))
        return 1
    failed = [r for r in results if r["status"] != STATUS_DONE]
    for r in failed:
        print(f"failed: {r['id']}: {r.get('error')}", file=sys.stderr)
    print(f"{len(results) - len(failed)}/{len(results)} trials done; report: {sweep_dir / 'report.md'}")
    return 1 if failed else 0


def _read_result(path: Path) -> dict:
    """A trial's result.json; {} where it is missing or damaged (the trial then runs again,
    resuming from its checkpoint)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _is_done(sweep_dir: Path, trial: dict) -> bool:
    return _read_result(sweep_dir / "trials" / trial["id"] / "result.json").get("status") == STATUS_DONE


if __name__ == "__main__":
    run_command(main)
