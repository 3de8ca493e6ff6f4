"""The evaluator's statistics against values worked out by hand."""

import math

import numpy as np
import pytest

from eval.episodes import METRICS
from eval.stats import bootstrap_ci, iqm, mean_ci, paired_difference, probability_of_improvement, wilson_interval


def test_iqm_drops_the_outer_quarters():
    assert iqm([8, 1, 7, 2, 6, 3, 5, 4]) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    # n = 5: a quarter is 1.25 values, so the ends go and 0.25 of each next value:
    # (0.75*2 + 3 + 0.75*10) / 2.5 = 4.8
    assert iqm([1, 2, 3, 10, 100]) == pytest.approx(4.8)
    assert iqm([7.0]) == 7.0


def test_bootstrap_of_two_values_spans_both():
    # Resampled means of [0, 1] are 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4: the 2.5th
    # and 97.5th percentiles are 0 and 1.
    assert bootstrap_ci([0.0, 1.0], seed=3) == (0.0, 1.0)
    assert bootstrap_ci([2.5] * 9, seed=3) == (2.5, 2.5)
    assert all(math.isnan(v) for v in bootstrap_ci([2.5]))  # one value: no interval


def test_bootstrap_is_reproducible_and_covers_the_mean():
    x = np.random.default_rng(0).normal(10.0, 2.0, 400)
    low, high = bootstrap_ci(x, seed=7)
    assert (low, high) == bootstrap_ci(x, seed=7)
    # The interval of a mean is about +-1.96 sigma/sqrt(n) = +-0.196 around it.
    assert low < x.mean() < high
    assert high - low == pytest.approx(2 * 1.96 * x.std() / math.sqrt(x.size), rel=0.15)


def test_mean_ci_skips_metrics_that_do_not_apply():
    stats = mean_ci([1.0, math.nan, 3.0])
    assert stats["mean"] == 2.0 and stats["n"] == 2
    assert math.isnan(mean_ci([math.nan])["mean"])


def test_wilson_interval_by_hand():
    # 0 of 10: centre = (z^2/2n)/(1+z^2/n) = half-width, so the interval is [0, 2*0.138767].
    low, high = wilson_interval(0, 10)
    assert low == pytest.approx(0.0, abs=1e-12) and high == pytest.approx(0.277533, abs=1e-5)
    # 5 of 10: symmetric about 0.5, half-width z*sqrt(0.025 + z^2/400)/(1+z^2/10) = 0.2634.
    low, high = wilson_interval(5, 10)
    assert (low + high) / 2 == pytest.approx(0.5) and high - 0.5 == pytest.approx(0.26340, abs=1e-4)


@pytest.mark.parametrize("n", [5, 10, 17, 20, 1000])
def test_wilson_bounds_are_exactly_0_and_1_at_the_ends(n):
    # The rounding of centre - half left 1.39e-17 at 0 of 20, a negative error bar for matplotlib.
    assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0


def test_probability_of_improvement_counts_ties_half():
    assert probability_of_improvement([1, 2, 3], [0, 2, 4]) == pytest.approx(0.5)  # one win, one tie, one loss
    assert probability_of_improvement([1, 2, 3], [0, 0, 0]) == 1.0
    assert probability_of_improvement([1, 2, 3], [0, 0, 0], higher_is_better=False) == 0.0
    with pytest.raises(ValueError, match="as many values"):
        probability_of_improvement([1, 2], [1])


def test_pairing_removes_the_scenario_spread():
    scenario = np.random.default_rng(1).normal(0.0, 5.0, 200)  # scenarios differ a lot
    a, b = scenario + 0.1, scenario
    diff = paired_difference(a, b, seed=0)
    assert diff["mean_difference"] == pytest.approx(0.1)
    assert diff["ci_low"] == pytest.approx(0.1) and diff["ci_high"] == pytest.approx(0.1)
    assert diff["p_improvement"] == 1.0
    # Unpaired, the two means' intervals overlap almost entirely.
    low_a, high_a = bootstrap_ci(a, seed=0)
    low_b, high_b = bootstrap_ci(b, seed=0)
    assert low_a < high_b and low_b < high_a


def test_reaction_and_detection_times_on_a_hand_made_trace():
    from eval.episodes import _detection_latencies_ms, _reaction_times_ms

    steps = np.arange(1, 21) * 0.01  # 10 ms policy steps
    motor = np.full(20, 2.0)
    motor[8:] = 2.3  # rises 0.3 N at the step ending at 90 ms
    # Onset at 42 ms: the force before it is 2.0, the first step end with >= 2.25 N is 90 ms.
    assert _reaction_times_ms([0.042], steps, motor) == [pytest.approx(48.0)]
    assert _reaction_times_ms([0.095], steps, motor) == []  # already high at the onset: no further rise
    # Detections within [-2, +50] ms of an onset count; the first one is the latency.
    assert _detection_latencies_ms([0.100, 0.300], [0.099, 0.103, 0.360]) == [pytest.approx(-1.0)]


def test_paired_comparisons_use_only_common_scenarios():
    from eval.summary import paired_comparisons

    def rows(policy, seeds, ret):
        return [{"policy": policy, "scenario_seed": s, **{m: 0.0 for m in METRICS if m != "episode_return"}, "episode_return": ret(s)} for s in seeds]

    by_policy = {"base": rows("base", [1, 2, 3], lambda s: 10.0 * s), "a": rows("a", [2, 3, 4], lambda s: 10.0 * s + 1.0)}
    diff = next(r for r in paired_comparisons(by_policy, "base") if r["metric"] == "episode_return")
    assert diff["n"] == 2 and diff["mean_difference"] == pytest.approx(1.0) and diff["p_improvement"] == 1.0
