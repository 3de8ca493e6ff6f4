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

import numpy as np

from eval.experiments.scripted import lost_line, sweep_main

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
    return sweep_main(
        sys.argv[1:] if argv is None else argv, "margin_oracle", __doc__, "stress", "margins", DEFAULT_MARGINS,
        "comma-separated grip margins over the holding force, each >= 0",
        lambda margin, args, seeds: run_oracle(margin, args.scenarios, seeds),
        lambda margin, r: f"margin {margin:.2f}: {lost_line(r)}",
    )


if __name__ == "__main__":
    sys.exit(main())
