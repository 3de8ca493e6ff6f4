"""The rule-based controller and the shipped PPO policy on held-out episodes, with the pads placed
at phase 0 of the wall's texture (ProstheticGrasp-v0's default, where the policy was trained)
and placed by a draw per episode (texture_phase=None): do the results lean on the placement?

    python results/placement_check/check.py > results/placement_check/check.txt

The same 200 scenario seeds (1000000 ..) in both; a placement drawn per episode takes one more
draw from the episode's generator, so the disturbance schedule and the cup are the same, but the
sensor's noise differs.  A research script for issue 4, not part of the package.
"""
import numpy as np

from eval.episodes import load_policy, run_episodes

SEEDS = range(1_000_000, 1_000_200)
COLUMNS = ("dropped", "slip_distance_mm", "slip_events", "detected_fraction", "mean_grip_force_n", "episode_return")
print(f"{'policy':30s} {'placement':10s} " + " ".join(f"{c:>18s}" for c in COLUMNS))
for spec in ("rule-based", "agents/pretrained/ppo_default"):
    policy = load_policy(spec)
    for name, phase in (("0", 0.0), ("drawn", None)):
        rows, _ = run_episodes(policy, "heldout", list(SEEDS), env_kwargs={"texture_phase": phase})
        means = [np.nanmean([float(r[c]) for r in rows]) for c in COLUMNS]
        print(f"{spec:30s} {name:10s} " + " ".join(f"{m:18.4f}" for m in means), flush=True)
