"""Aggregate per-episode rows into the evaluator's tables.

* ``policy_summary``: per policy, every metric's mean with its 95 % bootstrap interval
  (episodes resampled) and its median, the rates' Wilson intervals, and the interquartile mean of the
  return with its interval.
* ``paired_comparisons``: per policy against a baseline on the same scenario seeds, the
  mean paired difference of every metric with its interval (pairs resampled) and the
  probability that the policy does better on a scenario.
* ``win_probabilities``: P(row policy's return beats column policy's) on the same scenario.
* ``grouped``: the same, restricted to each material, each cup class (material and mass against
  ``train``'s range: ``envs.scenarios.cup_class``) and each disturbance kind.

All bootstrap draws derive from one ``seed``, so the same rows give the same tables.
"""

from __future__ import annotations

import math

import numpy as np

from eval.episodes import METRICS
from eval.stats import iqm_ci, mean_ci, paired_difference, probability_of_improvement, wilson_interval

RATE_METRICS = ("dropped", "crushed", "lost")
GROUP_BY = ("material", "cup_class", "disturbance")


def _column(rows, key) -> np.ndarray:
    # Metrics that do not apply to an episode are NaN (None once written to JSON).
    return np.array([math.nan if r[key] is None else float(r[key]) for r in rows], dtype=np.float64)


def policy_summary(rows: list[dict], *, seed: int = 0) -> dict:
    """Aggregates of one policy's rows (see the module docstring)."""
    out = {"episodes": len(rows)}
    for i, metric in enumerate(METRICS):
        stats = mean_ci(_column(rows, metric), seed=seed + i)
        out[metric] = stats["mean"]
        out[f"{metric}_ci_low"] = stats["ci_low"]
        out[f"{metric}_ci_high"] = stats["ci_high"]
        out[f"{metric}_n"] = stats["n"]
        out[f"{metric}_median"] = stats["median"]
    for metric in RATE_METRICS:
        low, high = wilson_interval(int(sum(bool(r[metric]) for r in rows)), len(rows))
        out[f"{metric}_wilson_low"], out[f"{metric}_wilson_high"] = low, high
    ret = iqm_ci(_column(rows, "episode_return"), seed=seed + 101)
    out["episode_return_iqm"] = ret["iqm"]
    out["episode_return_iqm_ci_low"] = ret["ci_low"]
    out["episode_return_iqm_ci_high"] = ret["ci_high"]
    return out


def _by_seed(rows) -> dict[int, dict]:
    return {int(r["scenario_seed"]): r for r in rows}


def paired_comparisons(rows_by_policy: dict[str, list[dict]], baseline: str, *, seed: int = 0) -> list[dict]:
    """Every other policy minus ``baseline`` on their common scenario seeds."""
    if baseline not in rows_by_policy:
        return []
    base = _by_seed(rows_by_policy[baseline])
    out = []
    for name, rows in rows_by_policy.items():
        if name == baseline:
            continue
        mine = _by_seed(rows)
        common = sorted(set(mine) & set(base))
        if not common:
            continue
        for i, (metric, (_, _, higher_is_better)) in enumerate(METRICS.items()):
            a = _column([mine[s] for s in common], metric)
            b = _column([base[s] for s in common], metric)
            diff = paired_difference(a, b, seed=seed + i, higher_is_better=higher_is_better)
            out.append({"policy": name, "baseline": baseline, "metric": metric, **diff})
    return out


def win_probabilities(rows_by_policy: dict[str, list[dict]], metric: str = "episode_return") -> dict[str, dict[str, float]]:
    """``p[a][b]``: probability that ``a`` does better than ``b`` on the same scenario."""
    higher = METRICS[metric][2]
    seeded = {name: _by_seed(rows) for name, rows in rows_by_policy.items()}
    table: dict[str, dict[str, float]] = {}
    for a, ra in seeded.items():
        table[a] = {}
        for b, rb in seeded.items():
            common = sorted(set(ra) & set(rb))
            if a == b or not common:
                table[a][b] = math.nan
                continue
            table[a][b] = probability_of_improvement(_column([ra[s] for s in common], metric), _column([rb[s] for s in common], metric), higher_is_better=higher)
    return table


def grouped(rows_by_policy: dict[str, list[dict]], baseline: str, *, seed: int = 0) -> tuple[list[dict], list[dict]]:
    """(summaries, paired comparisons) per material, per cup class (``envs.scenarios.cup_class``) and per disturbance kind."""
    summaries, pairs = [], []
    for key in GROUP_BY:
        values = sorted({r[key] for rows in rows_by_policy.values() for r in rows})
        for value in values:
            subset = {name: [r for r in rows if r[key] == value] for name, rows in rows_by_policy.items()}
            for name, rows in subset.items():
                if rows:
                    summaries.append({"policy": name, "group_by": key, "group": value, **policy_summary(rows, seed=seed)})
            for row in paired_comparisons({n: r for n, r in subset.items() if r}, baseline, seed=seed):
                pairs.append({"group_by": key, "group": value, **row})
    return summaries, pairs
