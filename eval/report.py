"""The evaluator's report: a Markdown page and the figures it shows.

* ``traces.png`` - matched episodes (the same scenario under every policy): grip force with
  the least holding force, true slip onsets and the striker's knocks; the Haar d1^2 with
  the paper's threshold; the streaming FFT weight estimate against the true mass; where
  an episode dropped or crushed the cup, a line at that moment in each of its panels.
* ``metrics.png`` - the main metrics per policy with the report's 95 % intervals (Wilson
  for the rates, bootstrap for the rest).
* ``tradeoff.png`` - drop rate against mean grip force, per policy and per material: the
  trade-off every grip controller makes.

Each figure has a ``*_figure`` function that returns the matplotlib ``Figure`` and a
``plot_*`` one that saves it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from eval.episodes import METRICS, REACTION_RISE_N, EpisodeTrace
from features import SLIP_THRESHOLD_D1SQ

FIGURE_METRICS = ("lost", "slip_distance_mm", "mean_grip_force_n", "safety_margin", "grip_change_n", "episode_return")
# Ranked as a user ranks them: cups kept, then a gentle and smooth grip.
TABLE_METRICS = ("lost", "dropped", "crushed", "mean_grip_force_n", "safety_margin", "grip_change_n", "peak_grip_force_n", "slip_distance_mm", "slip_events", "detection_latency_ms", "detected_fraction", "reaction_time_ms", "reacted_fraction", "effort_n", "episode_return")
RATE_LABELS = {"lost": "loss rate", "dropped": "drop rate", "crushed": "crush rate"}


def short_name(name: str) -> str:
    """A policy's label in figures: the run folder's name rather than its whole path."""
    path = Path(name)
    if path.suffix == ".zip":
        path = path.parent
    return path.name or name


def _fmt(value: float, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}"


def metric_title(metric: str) -> str:
    """A metric's label in figures, its unit once: ``slip_distance_mm`` is "slip distance (mm)"."""
    unit = METRICS[metric][0] if metric in METRICS else ""
    if metric in RATE_LABELS:
        label = RATE_LABELS[metric]
    else:
        # The name spells its unit as a suffix (_mm, _n, _n_per_m); the title says it in parentheses instead.
        suffix = "_" + unit.lower().replace("/", "_per_") if unit else ""
        stem = metric[: -len(suffix)] if suffix and metric.endswith(suffix) else metric
        label = stem.replace("_", " ")
    return f"{label} ({unit})" if unit else label


def interval(summary: dict, metric: str) -> tuple[float, float, str]:
    """``(low, high, kind)``: the 95 % interval the report gives ``metric`` in ``summary``.

    Rates get the Wilson interval, which stays honest at 0 of n; the rest the bootstrap.
    The table and the figures both read it here, so a figure cannot show another interval.
    """
    if f"{metric}_wilson_low" in summary:
        return _number(summary[f"{metric}_wilson_low"]), _number(summary[f"{metric}_wilson_high"]), "Wilson"
    return _number(summary[f"{metric}_ci_low"]), _number(summary[f"{metric}_ci_high"]), "bootstrap"


def _number(value) -> float:
    # Summaries read back from JSON hold None where the in-memory ones hold NaN.
    return math.nan if value is None else float(value)


def _cell(summary: dict, metric: str) -> str:
    digits = 1 if metric in ("episode_return", "detection_latency_ms", "reaction_time_ms") else 3
    mean = summary[metric]
    if mean is None or not math.isfinite(mean):
        return "-"
    low, high, _ = interval(summary, metric)
    return f"{_fmt(mean, digits)} [{_fmt(low, digits)}, {_fmt(high, digits)}]"


def _figure(**kwargs):
    # A bare Figure, not pyplot's: nothing global to switch or close, and the caller owns it.
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def save_figure(fig, path: Path) -> None:
    fig.savefig(path, dpi=110)


def _legend(ax, **kwargs) -> None:
    """A legend of every labelled artist of ``ax``, each label once (knocks and pours repeat)."""
    handles, labels = ax.get_legend_handles_labels()
    unique: dict[str, object] = {}
    for handle, label in zip(handles, labels):
        unique.setdefault(label, handle)
    ax.legend(list(unique.values()), list(unique), **{"fontsize": 6, **kwargs})


def loss_event(trace: EpisodeTrace, row: dict | None) -> tuple[str, float] | None:
    """``(how, when)`` the episode of ``trace`` lost its cup ("dropped", "crushed" or both, s), or None.

    The episode terminates on the step that loses the cup, and a step that loses it ends at
    that sample, so the trace's last step time is the moment; the episode's row says how.
    """
    if row is None or trace.step_time_s.size == 0:
        return None
    kinds = [kind for kind in ("dropped", "crushed") if row.get(kind)]
    return (" and ".join(kinds), float(trace.step_time_s[-1])) if kinds else None


def traces_figure(traces: dict[str, dict[int, EpisodeTrace]], seeds: list[int], rows: dict[str, list[dict]] | None = None):
    """The ``traces.png`` figure: a column per scenario seed, a line per policy.

    ``rows`` (per policy, the episode rows of those seeds) say which episodes dropped or
    crushed the cup; each is marked where it happened.  Without them no loss can be marked,
    and the title says so.
    """
    policies = list(traces)
    colors = {p: f"C{i}" for i, p in enumerate(policies)}
    by_seed = {name: {int(r["scenario_seed"]): r for r in policy_rows} for name, policy_rows in (rows or {}).items()}
    fig = _figure(figsize=(5.5 * len(seeds), 9.0))
    axes = fig.subplots(3, len(seeds), sharex="col", squeeze=False)
    for col, seed in enumerate(seeds):
        ax_f, ax_d, ax_m = axes[:, col]
        first = None
        for name in policies:
            tr = traces[name].get(seed)
            if tr is None:
                continue
            first = first or tr
            label, color = short_name(name), colors[name]
            t_samples = np.arange(tr.fsr_n.size) * 1e-3
            ax_f.plot(tr.step_time_s, tr.grip_force_n, color=color, lw=1.2, label=f"{label} grip")
            ax_f.plot(tr.step_time_s, tr.holding_force_n, color=color, lw=0.8, ls=":", label=f"{label} holding force")
            if tr.slip_onsets_s:
                onsets = np.asarray(tr.slip_onsets_s, dtype=np.float64)
                ax_f.plot(onsets, np.interp(onsets, tr.step_time_s, tr.grip_force_n), ls="none", marker="v", color=color, ms=6, label=f"{label} slip onset")
            ax_d.semilogy(t_samples, np.maximum(tr.d1sq, 1e-7), color=color, lw=0.8, label=label)
            ax_m.plot(t_samples, tr.mass_estimate_kg, color=color, lw=1.0, label=label)
            loss = loss_event(tr, by_seed.get(name, {}).get(seed))
            if loss is not None:
                how, when = loss
                for ax in (ax_f, ax_d, ax_m):
                    ax.axvline(when, color=color, lw=1.6, ls="-.", label=f"{label} {how}")
        if first is None:
            continue
        for event in first.disturbances:
            if event["kind"] == "impulse":
                for ax in (ax_f, ax_d):
                    ax.axvline(event["time_s"], color="0.6", lw=0.6, ls="--", label="striker's knock")
            else:
                for ax in (ax_f, ax_d, ax_m):
                    ax.axvspan(event["start_s"], event["start_s"] + event["duration_s"], color="tab:blue", alpha=0.08, label="pour")
        ax_d.axhline(SLIP_THRESHOLD_D1SQ, color="k", lw=0.8, ls="--", label="threshold")
        ax_m.axhline(first.true_mass_kg, color="k", lw=0.8, ls="--", label="true mass")
        ax_f.set_title(f"scenario seed {seed}")
        ax_f.set_ylabel("grip force (N)")
        ax_d.set_ylabel("Haar d1²")
        ax_m.set_ylabel("FFT weight estimate (kg)")
        ax_m.set_xlabel("time (s)")
        top = np.nanmax([np.nanmax(traces[n][seed].mass_estimate_kg) for n in policies if seed in traces[n] and np.isfinite(traces[n][seed].mass_estimate_kg).any()] or [1.0])
        ax_m.set_ylim(0, min(3.0, max(1.2 * first.true_mass_kg, 1.1 * top)))
        for ax in (ax_f, ax_d, ax_m):
            _legend(ax, loc="best", framealpha=0.7)
    title = "Matched episodes: the same scenario under every policy"
    if rows is None:
        title += " (no episode rows given: drops and crushes are not marked)"
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_traces(traces: dict[str, dict[int, EpisodeTrace]], seeds: list[int], path: Path, rows: dict[str, list[dict]] | None = None) -> None:
    save_figure(traces_figure(traces, seeds, rows), path)


def metrics_figure(summaries: dict[str, dict]):
    """The ``metrics.png`` figure: per policy, each of ``FIGURE_METRICS`` with the report's interval."""
    names = list(summaries)
    fig = _figure(figsize=(13, 6.5))
    axes = fig.subplots(2, 3)
    for ax, metric in zip(axes.ravel(), FIGURE_METRICS):
        means = np.array([_number(summaries[n][metric]) for n in names])
        bounds = [interval(summaries[n], metric) for n in names]
        low = np.array([b[0] for b in bounds])
        high = np.array([b[1] for b in bounds])
        x = np.arange(len(names))
        ax.bar(x, np.nan_to_num(means), color=[f"C{i}" for i in range(len(names))], alpha=0.8)
        # An interval that misses its mean by rounding (~1e-17) would make a negative bar
        # length, which errorbar refuses, and the whole figure would be lost for it.
        below = np.clip(np.nan_to_num(means - low), 0.0, None)
        above = np.clip(np.nan_to_num(high - means), 0.0, None)
        ax.errorbar(x, np.nan_to_num(means), yerr=[below, above], fmt="none", ecolor="k", capsize=4)
        ax.set_xticks(x, [short_name(n) for n in names], rotation=15, fontsize=8)
        ax.set_title(metric_title(metric), fontsize=10)
        kinds = sorted({b[2] for b in bounds})
        ax.set_ylabel(f"mean, 95 % {' / '.join(kinds)} interval", fontsize=8)
        if metric == "reaction_time_ms":
            ax.axhspan(60, 90, color="tab:green", alpha=0.15, label="human reflex")
            ax.legend(fontsize=7)
        if metric == "safety_margin":
            ax.axhspan(1.3, 1.4, color="tab:green", alpha=0.15, label="human")
            ax.legend(fontsize=7)
    fig.suptitle("Per-policy means with 95 % intervals: Wilson score for rates, bootstrap over episodes for the rest")
    fig.tight_layout()
    return fig


def plot_metrics(summaries: dict[str, dict], path: Path) -> None:
    save_figure(metrics_figure(summaries), path)


def tradeoff_figure(summaries: dict[str, dict], material_summaries: list[dict]):
    """The ``tradeoff.png`` figure: loss rate against mean grip force, per policy and material."""
    fig = _figure(figsize=(7, 5))
    ax = fig.subplots()
    markers = {"metal": "s", "plastic": "^", "paper": "o"}
    for i, (name, s) in enumerate(summaries.items()):
        x, y = _number(s["mean_grip_force_n"]), _number(s["lost"])
        x_low, x_high, _ = interval(s, "mean_grip_force_n")
        y_low, y_high, _ = interval(s, "lost")
        ax.errorbar(
            x, y,
            # Clipped for the reason metrics_figure gives.
            xerr=[[max(0.0, np.nan_to_num(x - x_low))], [max(0.0, np.nan_to_num(x_high - x))]],
            yerr=[[max(0.0, np.nan_to_num(y - y_low))], [max(0.0, np.nan_to_num(y_high - y))]],
            fmt="D", color=f"C{i}", ms=9, capsize=4, label=short_name(name),
        )
        for row in material_summaries:
            if row["policy"] == name and row["group_by"] == "material":
                ax.plot(row["mean_grip_force_n"], row["lost"], markers.get(row["group"], "x"), color=f"C{i}", alpha=0.5, ms=6)
    for material, marker in markers.items():
        ax.plot([], [], marker, color="0.4", alpha=0.6, label=material)
    ax.set_xlabel("mean grip force (N)")
    ax.set_ylabel("loss rate: dropped or crushed (Wilson 95 % interval)")
    ax.set_title("Cups lost against grip force: lower-left is better")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_tradeoff(summaries: dict[str, dict], material_summaries: list[dict], path: Path) -> None:
    save_figure(tradeoff_figure(summaries, material_summaries), path)


def write_markdown(path: Path, *, command: str, meta: dict, summaries: dict[str, dict], pairs: list[dict], wins: dict, group_summaries: list[dict], group_pairs: list[dict], failures: dict[str, str], figures: list[str], videos: list[str]) -> None:
    lines = [
        "# Policy evaluation",
        "",
        f"`{command}`",
        "",
        f"Scenario set `{meta['scenarios']}`, {meta['episodes']} episodes per policy on scenario seeds {meta['first_seed']}-{meta['first_seed'] + meta['episodes'] - 1} "
        f"(every policy meets the same scenarios); commit `{meta.get('git_commit')}`; " + ", ".join(f"{k} {v}" for k, v in meta.get("packages", {}).items() if v) + ".",
        "",
        "Means with 95 % bootstrap intervals over episodes (2000 resamples); loss (dropped or crushed), drop and crush rates with Wilson score intervals. "
        f"Reaction time: true slip onset to the motor force rising {REACTION_RISE_N} N, at the policy's step resolution, averaged over the onsets reacted to "
        "(`reacted_fraction` says how many); detection latency likewise over the onsets the Haar detector declared (`detected_fraction`). "
        "Safety margin: grip force over the least force that holds the current load, averaged over each episode (humans keep 1.3-1.4); its median over episodes has its own row. "
        "Grip change: mean |change| of the grip force from one policy step to the next.",
        "",
    ]
    if failures:
        lines += ["## Policies that could not be evaluated", ""] + [f"- `{name}`: {msg}" for name, msg in failures.items()] + [""]
    if summaries:
        lines += ["## Per policy", "", "| metric | " + " | ".join(f"`{short_name(n)}`" for n in summaries) + " |", "|---|" + "---|" * len(summaries)]
        for metric in TABLE_METRICS:
            unit = METRICS[metric][0]
            label = RATE_LABELS.get(metric, metric)
            lines.append(f"| {label}{f' ({unit})' if unit else ''} | " + " | ".join(_cell(s, metric) for s in summaries.values()) + " |")
        lines.append("| safety margin, median over episodes | " + " | ".join(_fmt(s["safety_margin_median"], 3) for s in summaries.values()) + " |")
        lines.append("| return IQM | " + " | ".join(f"{_fmt(s['episode_return_iqm'], 1)} [{_fmt(s['episode_return_iqm_ci_low'], 1)}, {_fmt(s['episode_return_iqm_ci_high'], 1)}]" for s in summaries.values()) + " |")
        lines.append("")
    if pairs:
        baseline = pairs[0]["baseline"]
        lines += [f"## Paired differences against `{short_name(baseline)}` (same scenarios)", "", "policy minus baseline, mean with 95 % interval (pairs resampled); P(better): share of scenarios where the policy does better, ties half.", "", "| policy | metric | difference | P(better) |", "|---|---|---|---|"]
        for row in pairs:
            lines.append(f"| `{short_name(row['policy'])}` | {row['metric']} | {_fmt(row['mean_difference'])} [{_fmt(row['ci_low'])}, {_fmt(row['ci_high'])}] | {_fmt(row['p_improvement'], 2)} |")
        lines.append("")
    if len(wins) > 1:
        names = list(wins)
        lines += ["## P(row's return beats column's) on the same scenario", "", "| | " + " | ".join(f"`{short_name(n)}`" for n in names) + " |", "|---|" + "---|" * len(names)]
        for a in names:
            lines.append(f"| `{short_name(a)}` | " + " | ".join(_fmt(wins[a][b], 2) for b in names) + " |")
        lines.append("")
    if group_summaries:
        lines += ["## By material and by disturbance", "", "`pour`: liquid poured in (knocks may come too); `impulse`: knocks only.", "", "| group | policy | episodes | loss rate | drop rate | slip (mm) | mean grip (N) | safety margin | return |", "|---|---|---|---|---|---|---|---|---|"]
        for row in group_summaries:
            lines.append(
                f"| {row['group_by']} = {row['group']} | `{short_name(row['policy'])}` | {row['episodes']} | {_cell(row, 'lost')} | {_cell(row, 'dropped')} | {_cell(row, 'slip_distance_mm')} | "
                f"{_cell(row, 'mean_grip_force_n')} | {_cell(row, 'safety_margin')} | {_cell(row, 'episode_return')} |"
            )
        lines.append("")
        shown = [r for r in group_pairs if r["metric"] in ("lost", "mean_grip_force_n", "episode_return")]
        if shown:
            lines += ["Paired differences against the baseline within each group:", "", "| group | policy | metric | difference | P(better) |", "|---|---|---|---|---|"]
            for row in shown:
                lines.append(f"| {row['group_by']} = {row['group']} | `{short_name(row['policy'])}` | {row['metric']} | {_fmt(row['mean_difference'])} [{_fmt(row['ci_low'])}, {_fmt(row['ci_high'])}] | {_fmt(row['p_improvement'], 2)} |")
            lines.append("")
    if figures:
        lines += ["## Figures", ""] + [f"![]({f})" for f in figures] + [""]
    if videos:
        lines += ["## Videos", ""] + [f"- [{v}]({v})" for v in videos] + [""]
    lines += ["Files: `episodes.csv` / `episodes.parquet` (one row per policy and episode), `summary.csv` (one row per policy), `paired.csv`, `groups.csv`, `summary.json`, `run.json`.", ""]
    path.write_text("\n".join(lines))
