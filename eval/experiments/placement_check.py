"""The rule-based controller and the shipped PPO policy on held-out episodes, with the pads placed
at phase 0 of the wall's texture (ProstheticGrasp-v0's default, where the policy was trained)
and placed by a draw per episode (texture_phase=None): do the results lean on the placement?

    python -m eval.experiments.placement_check > results/placement_check/check.txt

The same 200 scenario seeds (1000000 ..) in both; a placement drawn per episode takes one more
draw from the episode's generator, so the disturbance schedule and the cup are the same, but the
sensor's noise differs.
"""

from __future__ import annotations

import sys

import numpy as np

from envs.cli import ArgumentParser, error

FIRST_SEED = 1_000_000
POLICIES = ("rule-based", "agents/pretrained/ppo_default")
PLACEMENTS = (("0", 0.0), ("drawn", None))
COLUMNS = ("dropped", "slip_distance_mm", "slip_events", "detected_fraction", "mean_grip_force_n", "episode_return")


def header() -> str:
    return f"{'policy':30s} {'placement':10s} " + " ".join(f"{c:>18s}" for c in COLUMNS)


def rows(spec: str, episodes: int):
    """One line per placement: ``spec``'s mean of each column over the held-out episodes."""
    from eval.episodes import load_policy, run_episodes

    policy = load_policy(spec)
    for name, phase in PLACEMENTS:
        seeds = list(range(FIRST_SEED, FIRST_SEED + episodes))
        episode_rows, _ = run_episodes(policy, "heldout", seeds, env_kwargs={"texture_phase": phase})
        means = [np.nanmean([float(r[c]) for r in episode_rows]) for c in COLUMNS]
        yield f"{spec:30s} {name:10s} " + " ".join(f"{m:18.4f}" for m in means)


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.placement_check", description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=200, help="held-out episodes per policy and placement")
    parser.add_argument(
        "--policy", action="append", default=None, help=f"a policy to run (repeatable; default: {', '.join(POLICIES)})"
    )
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes < 1:
        return error(f"--episodes must be >= 1, got {args.episodes}")
    print(header())
    for spec in args.policy or POLICIES:
        for line in rows(spec, args.episodes):
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
