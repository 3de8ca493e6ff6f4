"""Train an SB3 agent on ProstheticGrasp-v1 into a run folder that is its own record.

    python -m train --algo ppo --features fsr_window,slip_dwt --scenarios train --timesteps 500000 --seed 0 --out runs/NAME
    python -m train --resume runs/NAME

Options override the algorithm's YAML hyperparameters (``train/hyperparams/<algo>.yml``
or ``--config FILE``); ``--hyperparams key=value`` overrides single entries.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import textwrap
from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputError, OutputFolder, env_kwargs_from_words, error, parse_key_values, run_command
from envs.cli import HelpFormatter as BaseHelpFormatter
from train.config import ALGOS, ENV_KWARGS_OWNERS, RUN_KEYS, ConfigError, TrainConfig, load_hyperparams


def comma_list(text: str) -> tuple[str, ...]:
    """``a,b`` as ``("a", "b")``; empty items are dropped (``validate`` refuses an empty list)."""
    return tuple(item for item in text.split(",") if item)


def option_name(f: dataclasses.Field) -> str:
    return "--" + f.name.replace("_", "-")


def default_text(f: dataclasses.Field) -> str:
    """A field's default in words, with its unit."""
    default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
    unit = f" {f.metadata['unit']}" if f.metadata["unit"] else ""
    if f.metadata["from_hyperparams"]:
        return f"the hyperparameters' {f.name}, else {default}{unit}"
    return f"{default}{unit}"


def add_config_options(parser: ArgumentParser) -> None:
    """One option per ``TrainConfig`` field that has one: its name, type, default and help
    all come from the field (``train.config.setting``)."""
    for f in dataclasses.fields(TrainConfig):
        meta = f.metadata
        if not meta["option"]:
            continue
        if isinstance(f.default, tuple):
            kind, default = comma_list, ",".join(f.default)  # argparse passes a str default through type
        elif isinstance(f.default, int) and not isinstance(f.default, bool):
            kind, default = int, f.default
        elif isinstance(f.default, str):
            kind, default = str, f.default
        else:
            raise TypeError(f"TrainConfig.{f.name}: no option for a {type(f.default).__name__} field")
        if meta["from_hyperparams"]:
            default = None  # not typed: config_from_args takes the hyperparameter file's value
            shown = default_text(f)
        else:
            shown = "%(default)s" + (f" {meta['unit']}" if meta["unit"] else "")
        help_text = f"{meta['help'].replace('%', '%%')} (default: {shown})"
        parser.add_argument(option_name(f), dest=f.name, type=kind, default=default, help=help_text)


def other_fields_epilog(width: int = 79) -> str:
    """The ``TrainConfig`` fields without an option, one paragraph each."""
    lines = ["config.yml also holds:"]
    for f in dataclasses.fields(TrainConfig):
        if not f.metadata["option"]:
            text = f"{f.name}: {f.metadata['help']} (default: {default_text(f)})"
            lines.append(textwrap.fill(text, width, initial_indent="  ", subsequent_indent="    "))
    return "\n".join(lines)  # argparse %-formats an epilog only where it holds %(prog)


class HelpFormatter(BaseHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """``envs.cli``'s, with the description and epilog as written (wrapped here)."""


def build_parser() -> ArgumentParser:
    description = textwrap.fill(__doc__.split("\n\n")[0], 79)
    p = ArgumentParser(prog="python -m train", description=description, epilog=other_fields_epilog(), formatter_class=HelpFormatter)
    add_config_options(p)
    p.add_argument("--out", type=Path, default=None, help="run folder (required unless --resume)")
    p.add_argument("--resume", type=Path, default=None, help="continue the run in this folder from its last checkpoint")
    p.add_argument("--config", type=Path, default=None, help="YAML hyperparameter file (rl-baselines3-zoo layout) instead of the algorithm's default")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE", help="override single hyperparameters (YAML values)")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="[SET:]KEY=VALUE", help="keyword arguments of the environment (YAML values), e.g. excess_force_weight=0.5; with SET: for the environments of that training scenario set only (and the periodic evaluation's, if it evaluates on SET), e.g. stress:excess_force_weight=0.25; recorded in config.yml's env_kwargs and scenario_env_kwargs")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def config_from_args(args) -> TrainConfig:
    hyper = load_hyperparams(args.algo, args.config) if args.algo in ALGOS else {}
    try:
        hyper.update(parse_key_values(args.hyperparams, "--hyperparams"))
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    values = {"hyperparams": {k: v for k, v in hyper.items() if k not in RUN_KEYS}}
    plain: list[str] = []
    per_set: dict[str, list[str]] = {}
    for word in args.env_kwargs:  # SET:KEY=VALUE: a colon before the key's end names the set
        if ":" in word.split("=", 1)[0]:
            name, item = word.split(":", 1)
            per_set.setdefault(name, []).append(item)
        else:
            plain.append(word)
    try:
        values["env_kwargs"] = env_kwargs_from_words(plain, ENV_KWARGS_OWNERS)
        values["scenario_env_kwargs"] = {name: env_kwargs_from_words(items, ENV_KWARGS_OWNERS) for name, items in per_set.items()}
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    for f in dataclasses.fields(TrainConfig):
        if f.metadata["option"] and getattr(args, f.name) is not None:
            values[f.name] = getattr(args, f.name)
        elif f.metadata["from_hyperparams"] and f.name in hyper:
            values[f.name] = hyper[f.name]  # as written there: validate refuses n_envs: 2.5
    return TrainConfig(**values).validate()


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
    except ConfigError as exc:
        return error(str(exc))
    folder = OutputFolder.claim(run_dir, "python -m train")  # locked until the run ends
    if folder is None:
        return USAGE_ERROR
    try:
        if args.resume is None:
            prepare_run_dir(run_dir, config, argv)
        result = train(config, run_dir, resume=args.resume is not None, progress=not args.no_progress)
    except ConfigError as exc:
        return error(str(exc))
    except OutputError as exc:  # a full disk, a folder made read-only mid-run
        error(str(exc))
        return 1
    finally:
        folder.release()
    fps = result.get("train_steps_per_s")
    print(f"{result['status']}: {result['steps']} steps in {run_dir}" + (f" at {fps:.0f} steps/s" if fps else ""))
    if result["status"] == "interrupted":
        print(f"resume with: python -m train --resume {run_dir}")
        return 130
    return 0


if __name__ == "__main__":
    run_command(main)
