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

from eval.experiments.scripted import lost_line, scripted_episodes, sweep_main

DEFAULT_MARGINS = (1.0, 1.2, 1.4, 1.6, 2.0)


def oracle_episodes(margin: float, scenarios: str, seeds) -> list[dict]:
    """The oracle at ``margin``, one row per scenario seed (``scripted_episodes``' columns and
    ``margin``); it adds nothing before the first step, whose ``info`` carries no holding force."""

    def act(_, info):
        return 0.0 if "holding_force_n" not in info else margin * info["holding_force_n"] - info["desired_force_n"]

    return [{"margin": margin, **row} for row in scripted_episodes(act, scenarios, seeds)]


def summarise(margin: float, rows: list[dict]) -> dict:
    """The share of ``rows``' cups lost, dropped and crushed, the Wilson interval of the first,
    and the mean grip force over all their steps (N)."""
    from eval.stats import wilson_interval

    n = len(rows)
    lost = sum(r["lost"] for r in rows)
    low, high = wilson_interval(lost, n)
    mean_grip = sum(r["grip_sum_n"] for r in rows) / sum(r["steps"] for r in rows)
    return {
        "margin": margin, "lost": lost / n, "lost_wilson": [low, high], "dropped": sum(r["dropped"] for r in rows) / n,
        "crushed": sum(r["crushed"] for r in rows) / n, "mean_grip_force_n": mean_grip,
    }  # fmt: skip


def run_oracle(margin: float, scenarios: str, seeds) -> dict:
    """The oracle at ``margin`` on the scenario seeds: cups lost, dropped, crushed, mean grip (N)."""
    return summarise(margin, oracle_episodes(margin, scenarios, seeds))


def main(argv: list[str] | None = None) -> int:
    return sweep_main(
        sys.argv[1:] if argv is None else argv, "margin_oracle", __doc__, "stress", "margins", DEFAULT_MARGINS,
        "comma-separated grip margins over the holding force, each >= 0",
        lambda margin, args, seeds: run_oracle(margin, args.scenarios, seeds),
        lambda margin, r: f"margin {margin:.2f}: {lost_line(r)}",
    )


if __name__ == "__main__":
    sys.exit(main())
