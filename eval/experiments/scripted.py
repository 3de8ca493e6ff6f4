"""What the scripted-policy experiments (``margin_oracle``, ``load_follow``, ``load_ratio``)
share: their scenario-seed arguments, a run folder with ``run.json`` beside one result file,
and the episode loop of a scripted policy (``scripted_episodes``)."""

from __future__ import annotations

from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputFolder, error, git_commit, write_json_atomic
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


def scripted_episodes(act, scenarios: str, seeds, feature_groups: list[str] | None = None) -> list[dict]:
    """``act(observation, info) -> added force (N)`` on the scenario seeds (``info`` is the last
    step's, or the reset's before the first step), one row per seed: the cup (``material``,
    ``mass_kg``), ``dropped``, ``crushed``, ``lost``, and the episode's ``steps``, ``grip_sum_n``
    (its grip forces summed, N), ``mean_grip_force_n`` and ``safety_margin`` (its mean grip over
    the holding force), the last two as ``python -m eval`` writes them to ``episodes.csv``."""
    import gymnasium as gym
    import numpy as np

    import envs

    env = gym.make(envs.ENV_ID, scenario=scenarios, feature_groups=feature_groups)
    rows = []
    for seed in seeds:
        obs, info = env.reset(seed=int(seed))
        cup = {"material": info["material"], "mass_kg": float(info["true_mass_kg"])}
        grip, holding = [], []
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(np.array([act(obs, info)], dtype=np.float32).reshape(1))
            grip.append(info["grip_force_n"])
            holding.append(info["holding_force_n"])
            done = terminated or truncated
        dropped, crushed = bool(info["dropped"]), bool(info["crushed"])
        rows.append({
            "scenario_seed": int(seed), **cup, "dropped": dropped, "crushed": crushed, "lost": dropped or crushed,
            "steps": len(grip), "grip_sum_n": float(np.sum(grip)), "mean_grip_force_n": float(np.mean(grip)),
            "safety_margin": float(np.mean(np.asarray(grip) / np.asarray(holding))),
        })  # fmt: skip
    env.close()
    return rows


def run_observed_rule(act, feature_groups: list[str], scenarios: str, seeds) -> dict:
    """``act(observation) -> added force (N)`` on the scenario seeds: the share of cups lost
    (dropped or crushed), its Wilson interval, and over episodes the mean of each episode's mean
    grip force and the median of its mean grip over the holding force, as ``python -m eval``
    summarises its ``episodes.csv`` (``mean_grip_force_n``, ``safety_margin``)."""
    import numpy as np

    from eval.stats import wilson_interval

    rows = scripted_episodes(lambda obs, _: act(obs), scenarios, seeds, feature_groups)
    n = len(rows)
    lost = sum(r["lost"] for r in rows)
    low, high = wilson_interval(lost, n)
    grips, margins = [r["mean_grip_force_n"] for r in rows], [r["safety_margin"] for r in rows]
    return {"lost": lost / n, "lost_wilson": [low, high], "mean_grip_force_n": float(np.mean(grips)), "median_safety_margin": float(np.median(margins))}


def sweep_main(argv: list[str], name: str, doc: str, default_scenarios: str, option: str, defaults, help: str, run, line, *, positive: bool = False, add_arguments=None, check=None) -> int:
    """A scripted experiment's command that sweeps one setting: ``--scenarios --episodes --seed
    --out`` and ``--<option>`` (comma-separated numbers >= 0, or > 0 with ``positive``), each
    bad value refused in one line before anything runs (``add_arguments(parser)`` and
    ``check(args) -> message or None`` for more options); then ``run(value, args, seeds) -> dict``
    per value, its ``line(value, result)`` printed, into ``OUT/<name>.json`` under ``option``."""
    p = episode_parser(name, doc, default_scenarios)
    p.add_argument(f"--{option}", default=",".join(map(str, defaults)), help=help)
    if add_arguments is not None:
        add_arguments(p)
    args = p.parse_args(argv)
    text = getattr(args, option)
    values = numbers(text)
    if message := episode_error(args):
        return error(message)
    if not values or (positive and min(values) <= 0):
        return error(f"--{option} must be comma-separated numbers {'>' if positive else '>='} 0, got {text!r}")
    if check is not None and (message := check(args)):
        return error(message)

    def run_one(value, seeds):
        result = run(value, args, seeds)
        print(line(value, result))
        return result

    return run_in_folder(name, argv, args, values, run_one, option)


def lost_line(result: dict) -> str:
    """``lost 0.012 [0.007, 0.021]  grip 2.10 N``: how a sweep's line starts."""
    low, high = result["lost_wilson"]
    return f"lost {result['lost']:.3f} [{low:.3f}, {high:.3f}]  grip {result['mean_grip_force_n']:.2f} N"


def run_in_folder(name: str, argv: list[str], args, settings: list, run_one, key: str, *, finish=None) -> int:
    """Claim ``args.out``, run ``run_one(setting, seeds)`` for each setting (each returns a dict
    and prints its line), and write ``OUT/<name>.json`` (the list under ``key``, or what
    ``finish(results, out)`` returns, a dict, which may write more files) and ``run.json``."""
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
        payload = {key: results} if finish is None else finish(results, args.out)
        write_json_atomic(args.out / f"{name}.json", {"command": command, **identity, **payload})
        write_json_atomic(args.out / "run.json", {**record, "status": "done"})
    return 0
