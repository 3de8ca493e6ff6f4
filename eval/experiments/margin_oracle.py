"""How many cups a grip with a fixed margin over the true holding force keeps: an upper bound
that no real policy reaches, since none is told the holding force.

    python -m eval.experiments.margin_oracle --scenarios stress --episodes 200 --seed 1000000 --out results/margin_oracle

The oracle commands, at every policy step, ``margin x holding_force_n - desired_force_n`` of
added force, where ``holding_force_n`` (from ``info``, the ground truth) is the least grip that
holds the cup's current load against its own friction: weight and poured liquid, not the
striker's knocks. So it tells how much margin the knocks and pours of a scenario set need, and
whether a policy that knew the load could keep more cups than the papers' controller at less
grip. ``OUT/margin_oracle.json``: per margin, the share of cups lost (dropped or crushed), their
Wilson interval and the mean grip force.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from envs.cli import ArgumentParser, OutputFolder, error, git_commit, write_json_atomic
from envs.scenarios import SCENARIO_SETS

DEFAULT_MARGINS = (1.0, 1.2, 1.4, 1.6, 2.0)


def run_oracle(margin: float, scenarios: str, seeds) -> dict:
    """The oracle at ``margin`` on the scenario seeds: cups lost, dropped, crushed, mean grip (N)."""
    import gymnasium as gym

    import envs
    from eval.stats import wilson_interval

    env = gym.make(envs.ENV_ID, scenario=scenarios)
    dropped = crushed = 0
    grips = []
    for seed in seeds:
        _, info = env.reset(seed=int(seed))
        done = False
        while not done:
            holding = info.get("holding_force_n")
            action = 0.0 if holding is None else margin * holding - info["desired_force_n"]
            _, _, terminated, truncated, info = env.step(np.array([action], dtype=np.float32))
            grips.append(info["grip_force_n"])
            done = terminated or truncated
        dropped += bool(info["dropped"])
        crushed += bool(info["crushed"])
    env.close()
    n = len(seeds)
    low, high = wilson_interval(dropped + crushed, n)
    return {"margin": margin, "lost": (dropped + crushed) / n, "lost_wilson": [low, high], "dropped": dropped / n, "crushed": crushed / n, "mean_grip_force_n": float(np.mean(grips))}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = ArgumentParser(prog="python -m eval.experiments.margin_oracle", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenarios", default="stress", help=f"scenario set: {', '.join(sorted(SCENARIO_SETS))}")
    p.add_argument("--episodes", type=int, default=200, help="episodes per margin (scenario seeds seed .. seed+episodes-1)")
    p.add_argument("--seed", type=int, default=1_000_000, help="first scenario seed")
    p.add_argument("--margins", default=",".join(map(str, DEFAULT_MARGINS)), help="comma-separated grip margins over the holding force, each >= 0")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    args = p.parse_args(argv)
    if args.scenarios not in SCENARIO_SETS:
        return error(f"--scenarios must be one of {', '.join(sorted(SCENARIO_SETS))}, got {args.scenarios!r}")
    if args.episodes < 1 or args.seed < 0:
        return error(f"--episodes must be >= 1 and --seed >= 0, got {args.episodes} and {args.seed}")
    try:
        margins = [float(m) for m in args.margins.split(",")]
    except ValueError:
        margins = []
    if not margins or min(margins) < 0:
        return error(f"--margins must be comma-separated numbers >= 0, got {args.margins!r}")
    command = "python -m eval.experiments.margin_oracle " + " ".join(argv)
    identity = {"scenarios": args.scenarios, "episodes": args.episodes, "first_seed": args.seed}
    folder = OutputFolder.claim(args.out, "python -m eval.experiments.margin_oracle", identity)
    if folder is None:
        return 2
    with folder:
        record = {"command": command, "status": "running", **identity, "git_commit": git_commit()}
        write_json_atomic(args.out / "run.json", record)
        seeds = range(args.seed, args.seed + args.episodes)
        results = []
        for margin in margins:
            results.append(run_oracle(margin, args.scenarios, seeds))
            r = results[-1]
            print(f"margin {margin:.2f}: lost {r['lost']:.3f} [{r['lost_wilson'][0]:.3f}, {r['lost_wilson'][1]:.3f}]  grip {r['mean_grip_force_n']:.2f} N")
        write_json_atomic(args.out / "margin_oracle.json", {"command": command, **identity, "margins": results})
        write_json_atomic(args.out / "run.json", {**record, "status": "done"})
    return 0


if __name__ == "__main__":
    sys.exit(main())
