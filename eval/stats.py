"""Statistics for comparing policies: bootstrap intervals, the interquartile mean, paired tests.

Pure numpy.  Every resampling function takes a ``seed`` so the same data give the same
interval.  Intervals are percentile bootstraps (the 2.5th and 97.5th percentiles of the
resampled statistic) except rates, which also get the Wilson score interval.

The unit of resampling is what is independent: episodes when one policy is evaluated on
many scenarios, training seeds when runs are compared (see ``train.sweep``).  Paired
statistics resample the *pairs* (the same scenario under both policies), which is what
makes a paired comparison tighter than two separate intervals.
"""

from __future__ import annotations

import math

import numpy as np

CONFIDENCE = 0.95
N_BOOTSTRAP = 2000  # resamples per interval: the percentiles move < 1 % of the interval beyond this


def _as_array(values, name: str) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    if x.size == 0:
        raise ValueError(f"{name} is empty: a statistic needs at least one value")
    return x


def finite(values) -> np.ndarray:
    """The finite values of ``values`` (metrics that do not apply to an episode are NaN)."""
    x = np.asarray(values, dtype=np.float64).reshape(-1)
    return x[np.isfinite(x)]


def iqm(values) -> float:
    """Interquartile mean: the mean of the middle 50 % of the values.

    With ``n`` values sorted, the lowest and highest ``n/4`` are dropped; a fractional
    quarter drops that fraction of the boundary values (the 25 % trimmed mean as
    ``scipy.stats.trim_mean`` defines it for ``n`` divisible by 4, and weighted in between).
    """
    x = np.sort(_as_array(values, "values"))
    n = x.size
    cut = n / 4.0
    weights = np.ones(n)
    whole = int(math.floor(cut))
    frac = cut - whole
    weights[:whole] = 0.0
    weights[n - whole :] = 0.0
    if frac > 0 and n - 2 * whole > 0:
        weights[whole] -= frac
        weights[n - whole - 1] -= frac
    return float(np.sum(weights * x) / np.sum(weights))


def bootstrap_ci(values, statistic=np.mean, *, seed: int = 0, n_bootstrap: int = N_BOOTSTRAP, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic`` over resamples of ``values``."""
    x = _as_array(values, "values")
    if x.size < 2:
        return (math.nan, math.nan)  # one value says nothing about its spread
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(n_bootstrap, x.size))
    if statistic is np.mean:
        stats = x[idx].mean(axis=1)  # vectorised: the common case
    else:
        stats = np.array([statistic(x[row]) for row in idx])
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(stats, [alpha, 1.0 - alpha])
    return (float(low), float(high))


def mean_ci(values, *, seed: int = 0) -> dict:
    """``{"mean", "ci_low", "ci_high", "median", "n"}`` over the finite values (NaN if none)."""
    x = finite(values)
    if x.size == 0:
        return {"mean": math.nan, "ci_low": math.nan, "ci_high": math.nan, "median": math.nan, "n": 0}
    low, high = bootstrap_ci(x, seed=seed)
    return {"mean": float(x.mean()), "ci_low": low, "ci_high": high, "median": float(np.median(x)), "n": int(x.size)}


def iqm_ci(values, *, seed: int = 0) -> dict:
    x = finite(values)
    if x.size == 0:
        return {"iqm": math.nan, "ci_low": math.nan, "ci_high": math.nan, "n": 0}
    low, high = bootstrap_ci(x, iqm, seed=seed)
    return {"iqm": iqm(x), "ci_low": low, "ci_high": high, "n": int(x.size)}


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a rate ``successes / n`` (good at rates near 0 or 1)."""
    if n <= 0:
        return (math.nan, math.nan)
    z = _normal_quantile(0.5 + confidence / 2.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 or n successes the bound is exactly 0 or 1; the formula's rounding leaves ~1e-17.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def _normal_quantile(p: float) -> float:
    # Inverse of the normal CDF by bisection on erf: exact enough, no scipy needed.
    low, high = -10.0, 10.0
    for _ in range(100):
        mid = 0.5 * (low + high)
        if 0.5 * (1 + math.erf(mid / math.sqrt(2))) < p:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def _paired(a, b) -> tuple[np.ndarray, np.ndarray]:
    x, y = _as_array(a, "a"), _as_array(b, "b")
    if x.shape != y.shape:
        raise ValueError(f"paired statistics need as many values in a as in b, got {x.size} and {y.size}")
    keep = np.isfinite(x) & np.isfinite(y)
    return x[keep], y[keep]


def probability_of_improvement(a, b, *, higher_is_better: bool = True) -> float:
    """P(a beats b on the same scenario): the share of pairs where ``a`` is better, ties
    counting one half.  0.5 means no difference."""
    x, y = _paired(a, b)
    if x.size == 0:
        return math.nan
    better = (x > y) if higher_is_better else (x < y)
    ties = x == y
    return float((better.sum() + 0.5 * ties.sum()) / x.size)


def paired_difference(a, b, *, seed: int = 0, higher_is_better: bool = True) -> dict:
    """Mean of ``a - b`` over the pairs with its bootstrap interval (pairs resampled), and
    the probability of improvement."""
    x, y = _paired(a, b)
    if x.size == 0:
        return {"mean_difference": math.nan, "ci_low": math.nan, "ci_high": math.nan, "p_improvement": math.nan, "n": 0}
    d = x - y
    low, high = bootstrap_ci(d, seed=seed)
    return {
        "mean_difference": float(d.mean()),
        "ci_low": low,
        "ci_high": high,
        "p_improvement": probability_of_improvement(x, y, higher_is_better=higher_is_better),
        "n": int(d.size),
    }
