"""The report's figures, inspected as matplotlib Figures built from real episodes.

Stress scenarios 1 and 2 are used because on seed 2 the zero policy drops the cup and the
rule-based controller crushes it, both before the episode's 2 s, while on seed 1 both keep
it; held-out scenarios 0-19 lose nothing under either policy.
"""

import json
import math

import pytest
from matplotlib.container import ErrorbarContainer

from eval import report
from eval.episodes import METRICS, run_episodes
from eval.policies import load_policy
from eval.evaluate import evaluate
from eval.summary import policy_summary

POLICIES = ("rule-based", "zero")
STRESS_SEEDS = [1, 2]
EPISODE_S = 2.0  # the environment's default episode_duration_s


@pytest.fixture(scope="module")
def stress():
    """Per policy, the rows and traces of stress scenarios 1 and 2."""
    runs = {name: run_episodes(load_policy(name), "stress", STRESS_SEEDS, trace_seeds=STRESS_SEEDS) for name in POLICIES}
    rows = {name: r[0] for name, r in runs.items()}
    traces = {name: r[1] for name, r in runs.items()}
    # What the tests below rely on; if the scenarios change, pick others that still show it.
    outcome = {(name, int(r["scenario_seed"])): (r["dropped"], r["crushed"]) for name, policy_rows in rows.items() for r in policy_rows}
    assert outcome == {("zero", 1): (False, False), ("zero", 2): (True, False), ("rule-based", 1): (False, False), ("rule-based", 2): (False, True)}
    return rows, traces


@pytest.fixture(scope="module")
def lossless(tmp_path_factory):
    """A whole evaluation in which no cup is lost: 20 episodes, where the Wilson formula's
    rounding used to leave a lower bound of 1.4e-17 above the rate of 0."""
    out = tmp_path_factory.mktemp("lossless")
    result = evaluate(list(POLICIES), scenarios="heldout", episodes=20, seed=0, out=out, trace_episodes=1)
    assert all(s["lost"] == 0.0 for s in result.summaries.values())
    return result, out


def _axes_by_title(fig) -> dict:
    return {ax.get_title(): ax for ax in fig.axes if ax.get_title()}


def _error_bars(ax) -> list[tuple[float, float]]:
    """(low, high) of each vertical error bar drawn on ``ax``, left to right."""
    (container,) = [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    _, _, (bars, *_) = container.lines
    return [(float(seg[0][1]), float(seg[1][1])) for seg in bars.get_segments()]


def test_metric_titles_say_each_unit_once():
    for metric, (unit, _, _) in METRICS.items():
        title = report.metric_title(metric)
        if unit:
            label = title.removesuffix(f" ({unit})")
            assert label != title, title
            assert "(" not in label and unit.lower() not in label.split(), title
        else:
            assert "(" not in title, title
    assert [report.metric_title(m) for m in ("slip_distance_mm", "grip_change_n", "mean_grip_force_n", "reaction_time_ms", "lost", "safety_margin")] == [
        "slip distance (mm)", "grip change (N)", "mean grip force (N)", "reaction time (ms)", "loss rate", "safety margin",
    ]


def test_metrics_figure_draws_the_reports_intervals_wilson_for_rates(stress):
    rows, _ = stress
    summaries = {name: policy_summary(policy_rows, seed=0) for name, policy_rows in rows.items()}
    fig = report.metrics_figure(summaries)
    axes = _axes_by_title(fig)
    assert list(axes) == [report.metric_title(m) for m in report.FIGURE_METRICS]
    assert "slip distance (mm)" in axes and "mean grip force (N)" in axes and "grip change (N)" in axes
    for metric in report.FIGURE_METRICS:
        drawn = _error_bars(axes[report.metric_title(metric)])
        for (low, high), name in zip(drawn, summaries):
            want_low, want_high, _ = report.interval(summaries[name], metric)
            assert (low, high) == pytest.approx((want_low, want_high), abs=1e-12), (metric, name)
    # One loss in two episodes: the bootstrap spans [0, 1], the Wilson interval does not.
    for (low, high), s in zip(_error_bars(axes["loss rate"]), summaries.values()):
        assert (s["lost_ci_low"], s["lost_ci_high"]) == (0.0, 1.0)
        assert (low, high) == pytest.approx((s["lost_wilson_low"], s["lost_wilson_high"]), abs=1e-12)
        assert 0.05 < low < 0.2 and 0.8 < high < 0.95


def test_traces_mark_each_drop_and_crush_where_it_happened(stress):
    rows, traces = stress
    fig = report.traces_figure(traces, STRESS_SEEDS, rows)
    columns = {seed: fig.axes[col::len(STRESS_SEEDS)] for col, seed in enumerate(STRESS_SEEDS)}  # subplots are row-major
    for ax in fig.axes:
        shown = {t.get_text() for t in ax.get_legend().get_texts()}
        for line in ax.lines:
            assert not line.get_label().startswith("_"), f"an unlabelled line in {ax.get_ylabel()!r}"
            assert line.get_label() in shown, line.get_label()
    for name, how in (("zero", "dropped"), ("rule-based", "crushed")):
        when = float(traces[name][2].step_time_s[-1])
        assert when < EPISODE_S - 0.1  # the episode ended at the loss, not at its time limit
        for ax in columns[2]:
            marks = [line for line in ax.lines if line.get_label() == f"{name} {how}"]
            assert len(marks) == 1, (ax.get_ylabel(), [line.get_label() for line in ax.lines])
            assert list(marks[0].get_xdata()) == [when, when]
    for ax in columns[1]:
        assert not [line.get_label() for line in ax.lines if "dropped" in line.get_label() or "crushed" in line.get_label()]


def test_traces_without_rows_say_that_losses_are_not_marked(stress):
    _, traces = stress
    fig = report.traces_figure(traces, STRESS_SEEDS)
    assert "not marked" in fig._suptitle.get_text()
    assert not [line for ax in fig.axes for line in ax.lines if "dropped" in line.get_label()]


def test_a_policy_that_loses_nothing_gets_every_figure_with_its_wilson_interval(lossless):
    result, out = lossless
    assert json.loads((out / "run.json").read_text())["output_errors"] == {}
    for name in ("traces.png", "metrics.png", "tradeoff.png"):
        assert (out / name).stat().st_size > 0, name
    loss_row = next(line for line in (out / "report.md").read_text().splitlines() if line.startswith("| loss rate |"))
    drawn = _error_bars(_axes_by_title(report.metrics_figure(result.summaries))["loss rate"])
    for (low, high), s, cell in zip(drawn, result.summaries.values(), loss_row.split("|")[2:]):
        assert s["lost_wilson_low"] == 0.0 and 0.15 < s["lost_wilson_high"] < 0.17
        assert (low, high) == (0.0, s["lost_wilson_high"])
        assert cell.strip() == f"0.000 [0.000, {high:.3f}]"  # the figure shows what the table says


def test_an_interval_that_misses_its_mean_by_rounding_still_draws(lossless):
    result, _ = lossless
    # What the Wilson formula gave at 0 of 20 before its ends were pinned: errorbar refused
    # the negative bar length, and metrics.png and tradeoff.png were not written.
    nudged = {name: {**s, "lost_wilson_low": 1.3877787807814457e-17} for name, s in result.summaries.items()}
    drawn = _error_bars(_axes_by_title(report.metrics_figure(nudged))["loss rate"])
    assert all(low == 0.0 and math.isfinite(high) for low, high in drawn)
    report.tradeoff_figure(nudged, [])
