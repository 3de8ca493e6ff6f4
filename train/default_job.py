"""The default job: train the default PPO policy, then benchmark it against the papers'
rule-based controller on the held-out scenarios, side by side.

    python -m train.default_job [--timesteps 400000] [--episodes 200] [--out runs/default]
    python -m train.default_job --policy agents/pretrained/ppo_default   # benchmark only

Both policies meet the same ``--episodes`` held-out scenarios (seeds ``--seed`` + i).
Writes ``episodes.csv`` and ``summary.json`` under ``<out>/benchmark_heldout/``.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

from envs.cli import USAGE_ERROR, error, make_out_dir, progress_printer

DEFAULT_TIMESTEPS = 400_000
BENCHMARK_SEED = 1_000_000  # held-out scenario seeds start here: none is a training seed


def benchmark(policy_spec: str, episodes: int, seed: int, out: Path) -> dict:
    from eval.episodes import EPISODE_COLUMNS, format_table, load_policy, run_episodes, summarize

    import gymnasium as gym

    import envs

    env_kwargs = {"scenario": "heldout"}

    def env_factory(_):
        return gym.make(envs.ENV_ID, **env_kwargs)

    seeds = [seed + i for i in range(episodes)]
    rows, summaries = [], {}
    for spec in (policy_spec, "rule-based"):
        policy = load_policy(spec, env_factory)
        episode_rows = run_episodes(policy, env_kwargs, seeds, progress=progress_printer("episodes"))
        rows += episode_rows
        summaries[policy.name] = summarize(episode_rows)
    folder = out / "benchmark_heldout"
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "episodes.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, EPISODE_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    (folder / "summary.json").write_text(json.dumps({"episodes": episodes, "first_seed": seed, "scenario": "heldout", "policies": summaries}, indent=2))
    print(format_table(summaries))
    print(f"wrote {folder / 'episodes.csv'} and {folder / 'summary.json'}")
    return summaries


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="python -m train.default_job", description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=DEFAULT_TIMESTEPS, help="training budget of the default PPO policy")
    parser.add_argument("--episodes", type=int, default=200, help="held-out episodes per policy")
    parser.add_argument("--seed", type=int, default=BENCHMARK_SEED, help="first held-out scenario seed")
    parser.add_argument("--out", type=Path, default=Path("runs/default"), help="run folder (training and benchmark)")
    parser.add_argument("--policy", default=None, help="benchmark this run folder or model instead of training one")
    args = parser.parse_args(argv)
    if args.timesteps < 1 or args.episodes < 1 or args.seed < 0:
        return error("--timesteps and --episodes must be >= 1 and --seed >= 0")
    from eval.episodes import PolicyError

    policy = args.policy
    if policy is None:
        from train.__main__ import main as train_main

        run = args.out
        if (run / "run.json").exists() and json.loads((run / "run.json").read_text()).get("status") == "done":
            print(f"{run} is already trained; benchmarking it")
        else:
            train_args = ["--resume", str(run)] if (run / "config.yml").exists() else ["--algo", "ppo", "--timesteps", str(args.timesteps), "--out", str(run)]
            status = train_main(train_args)
            if status != 0:
                return status
        policy = str(run)
    elif not make_out_dir(args.out):
        return USAGE_ERROR
    try:
        benchmark(policy, args.episodes, args.seed, args.out)
    except PolicyError as exc:
        return error(str(exc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
