"""How many cups a grip that follows the FSR-read load keeps: what the ``load`` feature alone
tells a policy, with no learning.

    python -m eval.experiments.load_follow --scenarios heldout --episodes 200 --seed 1000000 --out results/load_follow_heldout

The rule adds ``gain x max(0, change - deadband_n)`` to the user's force at every policy step,
where ``change`` is the ``load`` group's second entry (``features.load``: the wall's friction
on the thumb, read off the tilted FSR and the motor force, smoothed over 0.1 s, minus the
settled grasp's). It sees nothing but the observation, so, unlike ``margin_oracle``, it is a
policy a real hand could run. The user's force already holds the empty cup with 1.3-2 times
its holding force (``envs.scenarios``); the rule adds grip only as the load grows, by a pour or
by a knock that leaves the cup resting lower on the pads. ``OUT/load_follow.json``: per gain,
the share of cups lost (dropped or crushed), their Wilson interval, and over episodes the mean
of each episode's mean grip force and the median of its mean grip over the holding force, as
``python -m eval`` summarises its ``episodes.csv`` (``mean_grip_force_n``, ``safety_margin``).
"""

from __future__ import annotations

import sys

from eval.experiments.scripted import lost_line, run_observed_rule, sweep_main

DEFAULT_GAINS = (1.0, 2.0, 3.0)
# A knock can leave the cup resting a few tenths of a newton differently on the pads; a held-out
# pour adds 0.2-4 N of weight, about half of it on the thumb.
DEFAULT_DEADBAND_N = 0.5


def run_rule(gain: float, deadband_n: float, scenarios: str, seeds) -> dict:
    """The rule at ``gain`` on the scenario seeds: cups lost, mean grip (N), median margin."""
    result = run_observed_rule(lambda obs: gain * max(0.0, float(obs[-1]) - deadband_n), ["load"], scenarios, seeds)
    return {"gain": gain, "deadband_n": deadband_n, **result}


def main(argv: list[str] | None = None) -> int:
    def add_arguments(p):
        p.add_argument("--deadband-n", type=float, default=DEFAULT_DEADBAND_N, help="load change (N) below which the rule adds nothing, >= 0")

    return sweep_main(
        sys.argv[1:] if argv is None else argv, "load_follow", __doc__, "heldout", "gains", DEFAULT_GAINS,
        "comma-separated gains, newtons of grip per newton of load change, each >= 0",
        lambda gain, args, seeds: run_rule(gain, args.deadband_n, args.scenarios, seeds),
        lambda gain, r: f"gain {gain:.2f}: {lost_line(r)}  median margin {r['median_safety_margin']:.2f}",
        add_arguments=add_arguments,
        check=lambda args: None if args.deadband_n >= 0 else f"--deadband-n must be a number of newtons >= 0, got {args.deadband_n}",
    )


if __name__ == "__main__":
    sys.exit(main())
