"""What the scripted-policy experiments (``margin_oracle``, ``load_follow``) share: their
scenario-seed arguments and a run folder with ``run.json`` beside one result file."""

from __future__ import annotations

from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputFolder, git_commit, write_json_atomic
from envs.scenarios import SCENARIO_SETS


def episode_parser(name: str, doc: str, default_scenarios: str) -> ArgumentParser:
    """``python -m eval.experiments.<name>``'s parser with ``--scenarios --episodes --seed --out``."""
    p = ArgumentParser(prog=f"python -m eval.experiments.{name}", description=doc.split("\n\n")[0])
    p.add_argument("--scenarios", default=default_scenarios, help=f"scenario set: {', '.join(sorted(SCENARIO_SETS))}")
    p.add_argument("--episodes", type=int, default=200, help="episodes per setting (scenario seeds seed .. seed+episodes-1)")
    p.add_argument("--seed", type=int, default=1_000_000, help="first scenario seed")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    return p


def episode_error(args) -> str | None:
    """The one-line complaint about ``--scenarios/--episodes/--seed``, or None."""
    if args.scenarios not in SCENARIO_SETS:
        return f"--scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {args.scenarios!r}"
    if args.episodes < 1 or args.seed < 0:
        return f"--episodes must be >= 1 and --seed >= 0, got {args.episodes} and {args.seed}"
    return None


def numbers(text: str) -> list[float] | None:
    """Comma-separated numbers >= 0, or None if ``text`` is not that."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        return None
    return values if values and all(v >= 0 for v in values) else None


def run_in_folder(name: str, argv: list[str], args, settings: list, run_one, key: str) -> int:
    """Claim ``args.out``, run ``run_one(setting, seeds)`` for each setting (each returns a dict
    and prints its line), and write ``OUT/<name>.json`` (the list under ``key``) and ``run.json``."""
    command = f"python -m eval.experiments.{name} " + " ".join(argv)
    identity = {"scenarios": args.scenarios, "episodes": args.episodes, "first_seed": args.seed}
    folder = OutputFolder.claim(args.out, f"python -m eval.experiments.{name}", identity)
    if folder is None:
        return USAGE_ERROR
    with folder:
        record = {"command": command, "status": "running", **identity, "git_commit": git_commit()}
        write_json_atomic(args.out / "run.json", record)
        seeds = range(args.seed, args.seed + args.episodes)
        results = [run_one(setting, seeds) for setting in settings]
        write_json_atomic(args.out / f"{name}.json", {"command": command, **identity, key: results})
        write_json_atomic(args.out / "run.json", {**record, "status": "done"})
    return 0
