"""Train an SB3 agent on ProstheticGrasp-v0 into a run folder that is its own record.

    python -m train --algo ppo --features fsr_window,slip_dwt --scenarios train --timesteps 500000 --seed 0 --out runs/NAME
    python -m train --resume runs/NAME

Options override the algorithm's YAML hyperparameters (``train/hyperparams/<algo>.yml``
or ``--config FILE``); ``--hyperparams key=value`` overrides single entries.
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from envs.cli import ArgumentParser, error
from envs.scenarios import SCENARIO_SETS
from features.observations import FEATURE_GROUPS
from train.config import ALGOS, RUN_KEYS, ConfigError, TrainConfig, load_hyperparams


def build_parser() -> ArgumentParser:
    p = ArgumentParser(prog="python -m train", description=__doc__.split("\n\n")[0])
    p.add_argument("--algo", default="ppo", help=f"SB3 algorithm: {', '.join(ALGOS)}")
    p.add_argument("--features", default="fsr_window", help=f"comma-separated feature groups the policy observes: {', '.join(FEATURE_GROUPS)}")
    p.add_argument("--scenarios", default="train", help=f"scenario set to train on: {', '.join(sorted(SCENARIO_SETS))}")
    p.add_argument("--eval-scenarios", default="val", help="scenario set of the periodic evaluation that keeps the best model")
    p.add_argument("--timesteps", type=int, default=100_000, help="environment steps to train for (policy steps; PPO trains whole rollouts of n_steps x n_envs, so it may run past this)")
    p.add_argument("--seed", type=int, default=0, help="one seed for python, numpy, torch and the environments")
    p.add_argument("--out", type=Path, default=None, help="run folder (required unless --resume)")
    p.add_argument("--resume", type=Path, default=None, help="continue the run in this folder from its last checkpoint")
    p.add_argument("--config", type=Path, default=None, help="YAML hyperparameter file (rl-baselines3-zoo layout) instead of the algorithm's default")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE", help="override single hyperparameters (YAML values)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel environments (default: from the hyperparameters)")
    p.add_argument("--eval-freq", type=int, default=10_000, help="evaluate every this many steps (0: never)")
    p.add_argument("--eval-episodes", type=int, default=10, help="episodes per evaluation")
    p.add_argument("--checkpoint-freq", type=int, default=10_000, help="checkpoint every this many steps")
    p.add_argument("--torch-threads", type=int, default=1, help="torch threads; 1 makes a seed reproduce the same model")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def config_from_args(args) -> TrainConfig:
    hyper = load_hyperparams(args.algo if args.algo in ALGOS else "ppo", args.config) if args.algo in ALGOS else {}
    for item in args.hyperparams:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--hyperparams takes KEY=VALUE, got {item!r}")
        try:
            hyper[key] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ConfigError(f"--hyperparams {key}: {value!r} is not a YAML value") from None
    config = TrainConfig(
        algo=args.algo,
        features=tuple(f for f in args.features.split(",") if f),
        scenarios=args.scenarios,
        eval_scenarios=args.eval_scenarios,
        timesteps=args.timesteps,
        seed=args.seed,
        n_envs=args.n_envs if args.n_envs is not None else int(hyper.get("n_envs", 1)),
        normalize=hyper.get("normalize", True),
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        checkpoint_freq=args.checkpoint_freq,
        torch_threads=args.torch_threads,
        hyperparams={k: v for k, v in hyper.items() if k not in RUN_KEYS},
    )
    return config.validate()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args = parser.parse_args(argv)
    from train.run import check_buildable, check_run_dir_free, load_run_config, prepare_run_dir, train

    try:
        if args.resume is not None:
            # A resumed run keeps its own configuration: an option beside --resume would be ignored.
            typed = {word.split("=")[0] for word in argv if word.startswith("-")}
            given = [a.option_strings[0] for a in parser._actions if a.dest not in ("resume", "no_progress", "help") and typed & set(a.option_strings)]
            if given:
                raise ConfigError(f"--resume continues {args.resume} with its own config.yml; drop {', '.join(given)}")
            run_dir = args.resume
            config = load_run_config(run_dir)
        else:
            if args.out is None:
                raise ConfigError("--out is required (or --resume RUN)")
            config = config_from_args(args)
            check_run_dir_free(args.out)  # before the seconds check_buildable takes
            check_buildable(config)
            run_dir = args.out
            prepare_run_dir(run_dir, config, argv)
    except ConfigError as exc:
        return error(str(exc))
    try:
        result = train(config, run_dir, resume=args.resume is not None, progress=not args.no_progress)
    except ConfigError as exc:
        return error(str(exc))
    fps = result.get("train_steps_per_s")
    print(f"{result['status']}: {result['steps']} steps in {run_dir}" + (f" at {fps:.0f} steps/s" if fps else ""))
    if result["status"] == "interrupted":
        print(f"resume with: python -m train --resume {run_dir}")
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
