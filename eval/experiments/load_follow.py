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

import numpy as np

from envs.cli import error
from eval.experiments.scripted import episode_error, episode_parser, numbers, run_in_folder

DEFAULT_GAINS = (1.0, 2.0, 3.0)
# A knock can leave the cup resting a few tenths of a newton differently on the pads; a held-out
# pour adds 0.2-4 N of weight, about half of it on the thumb.
DEFAULT_DEADBAND_N = 0.5


def run_rule(gain: float, deadband_n: float, scenarios: str, seeds) -> dict:
    """The rule at ``gain`` on the scenario seeds: cups lost, mean grip (N), median margin."""
    import gymnasium as gym

    import envs
    from eval.stats import wilson_interval

    env = gym.make(envs.ENV_ID, scenario=scenarios, feature_groups=["load"])
    lost, grips, margins = 0, [], []
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        grip, holding = [], []
        done = False
        while not done:
            action = gain * max(0.0, float(obs[-1]) - deadband_n)
            obs, _, terminated, truncated, info = env.step(np.array([action], dtype=np.float32))
            grip.append(info["grip_force_n"])
            holding.append(info["holding_force_n"])
            done = terminated or truncated
        lost += bool(info["dropped"] or info["crushed"])
        grips.append(float(np.mean(grip)))
        margins.append(float(np.mean(np.asarray(grip) / np.asarray(holding))))
    env.close()
    n = len(seeds)
    low, high = wilson_interval(lost, n)
    return {"gain": gain, "deadband_n": deadband_n, "lost": lost / n, "lost_wilson": [low, high], "mean_grip_force_n": float(np.mean(grips)), "median_safety_margin": float(np.median(margins))}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = episode_parser("load_follow", __doc__, "heldout")
    p.add_argument("--gains", default=",".join(map(str, DEFAULT_GAINS)), help="comma-separated gains, newtons of grip per newton of load change, each >= 0")
    p.add_argument("--deadband-n", type=float, default=DEFAULT_DEADBAND_N, help="load change (N) below which the rule adds nothing, >= 0")
    args = p.parse_args(argv)
    gains = numbers(args.gains)
    if message := episode_error(args):
        return error(message)
    if not gains:
        return error(f"--gains must be comma-separated numbers >= 0, got {args.gains!r}")
    if not args.deadband_n >= 0:
        return error(f"--deadband-n must be a number of newtons >= 0, got {args.deadband_n}")

    def run_one(gain, seeds):
        r = run_rule(gain, args.deadband_n, args.scenarios, seeds)
        print(f"gain {gain:.2f}: lost {r['lost']:.3f} [{r['lost_wilson'][0]:.3f}, {r['lost_wilson'][1]:.3f}]  grip {r['mean_grip_force_n']:.2f} N  median margin {r['median_safety_margin']:.2f}")
        return r

    return run_in_folder("load_follow", argv, args, gains, run_one, "gains")


if __name__ == "__main__":
    sys.exit(main())
