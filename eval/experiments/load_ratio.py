"""How many cups the load-ratio rule keeps at each scale of the user's force: how its default
was chosen (``agents.LoadRatioRule``).

    python -m eval.experiments.load_ratio --scenarios train --episodes 1000 --seed 3000000 --out results/load_ratio_train

The rule asks for ``s x F_d x max(1, L / L_0)``: the user's force scaled by how much the
FSR-read load ``L`` (``features.load``) has grown since the settled grasp's ``L_0``.  It reads
the observation alone.  ``OUT/load_ratio.json``: per scale ``s``, the share of cups lost
(dropped or crushed), their Wilson interval, the mean grip force and the median grip over the
holding force (``eval.experiments.scripted.run_observed_rule``).  The default scale is the
gentlest of these that loses no more of ``train``'s cups than the papers' controller on the same
scenarios (``python -m eval --policy rule-based``), so that no held-out or stress cup chose it.
"""

from __future__ import annotations

import sys

from eval.experiments.scripted import lost_line, run_observed_rule, sweep_main

DEFAULT_SCALES = (0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0)


def run_rule(scale: float, scenarios: str, seeds) -> dict:
    """The rule at ``scale`` on the scenario seeds: cups lost, mean grip (N), median margin."""
    import gymnasium as gym

    import envs
    from agents import LoadRatioRule
    from agents.load_ratio import FEATURE_GROUPS

    env = gym.make(envs.ENV_ID, feature_groups=list(FEATURE_GROUPS))
    rule = LoadRatioRule.for_env(env, user_force_scale=scale)
    env.close()
    result = run_observed_rule(lambda obs: float(rule.predict(obs)[0][0]), list(FEATURE_GROUPS), scenarios, seeds)
    return {"user_force_scale": scale, **result}


def main(argv: list[str] | None = None) -> int:
    return sweep_main(
        sys.argv[1:] if argv is None else argv, "load_ratio", __doc__, "train", "scales", DEFAULT_SCALES,
        "comma-separated scales of the user's force, each > 0",
        lambda scale, args, seeds: run_rule(scale, args.scenarios, seeds),
        lambda scale, r: f"scale {scale:.2f}: {lost_line(r)}  median margin {r['median_safety_margin']:.2f}",
        positive=True,
    )


if __name__ == "__main__":
    sys.exit(main())
