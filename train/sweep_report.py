"""The ablation report of a sweep: what each feature set does, with intervals over seeds.

The unit of replication is the training seed: a trial's metric is its mean over the
evaluation episodes, and intervals are percentile bootstraps over the seeds.  A feature
set is compared with the baseline feature set *paired*: the same algorithm and training
seed, evaluated on the same scenarios, so the difference per seed removes the scenario
spread; P(better) is the share of (seed, scenario) pairs where the feature set does
better, ties half.  The rule-based controller, evaluated once on the same scenarios, is
the external reference.

Writes ``report.md``, ``ablation.csv``, ``ablation_paired.csv``, ``trials.csv`` and
``ablation.png`` into the sweep folder.

Only whole evaluations are reported: a trial's ``eval/episodes.csv`` must hold every one of
the sweep's ``eval_episodes`` scenario seeds once, with every metric that each episode has
(``ALWAYS_DEFINED``) finite.  A damaged one (a truncated file, a missing or non-finite value)
is refused in one line and its trial counted failed, so the sweep exits 1; the sweep's next
run evaluates it again (``evaluation_problem``).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from envs.cli import write_csv_atomic
from eval.episodes import METRICS
from eval.report import RATE_LABELS
from eval.stats import finite, iqm_ci, mean_ci, probability_of_improvement

# The metrics every episode has; the slip detector's and the reflex's are NaN in an episode
# without a slip onset.
ALWAYS_DEFINED = tuple(m for m in METRICS if m not in ("detection_latency_ms", "detected_fraction", "reaction_time_ms", "reacted_fraction"))
REPORT_METRICS = ("episode_return", "lost", "dropped", "mean_grip_force_n", "safety_margin", "grip_change_n", "slip_distance_mm", "reaction_time_ms")
BASELINE_POLICY = "rule-based"


def evaluate_baseline(sweep_dir: Path, config) -> None:
    """The rule-based controller on the sweep's evaluation scenarios (once; reused after)."""
    from eval.evaluate import evaluate

    evaluate([BASELINE_POLICY], scenarios=config.eval_scenarios, episodes=config.eval_episodes, seed=config.eval_seed, out=sweep_dir / "baseline", figures=False, env_kwargs=config.eval_env_kwargs(), command="sweep baseline")


def _read_rows(path: Path) -> list[dict]:
    """The episodes of an ``episodes.csv``, metrics as floats (NaN where a value is empty or
    unreadable: ``evaluation_problem`` tells a damaged file from a metric that does not apply)."""
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for key in (*METRICS, "scenario_seed"):
            r[key] = _number(r.get(key))
    return rows


def _number(value) -> float:
    if value in ("True", "False"):
        return float(value == "True")
    try:
        return float(value)
    except (TypeError, ValueError):  # empty, missing (a short row) or cut mid-value
        return math.nan


def evaluation_problem(path: Path, config) -> str | None:
    """Why the evaluation in ``path`` (an ``episodes.csv``) cannot be reported, in one line;
    None where it holds each of the sweep's ``eval_episodes`` scenario seeds once, with every
    ``ALWAYS_DEFINED`` metric finite."""
    try:
        rows = _read_rows(path)
    except (OSError, csv.Error, UnicodeDecodeError) as exc:
        return f"{path} is unreadable ({type(exc).__name__})"
    expected = [config.eval_seed + i for i in range(config.eval_episodes)]
    seeds = sorted(r["scenario_seed"] for r in rows)
    if len(rows) != len(expected):
        return f"{path} holds {len(rows)} of its {len(expected)} episodes"
    if seeds != expected:
        return f"{path} does not hold the scenario seeds {expected[0]}-{expected[-1]} once each"
    for r in rows:
        bad = [m for m in ALWAYS_DEFINED if not math.isfinite(r[m])]
        if bad:
            return f"{path}: the episode of scenario seed {int(r['scenario_seed'])} has no finite {', '.join(bad)}"
    return None


def _per_seed(rows_by_seed: dict[int, list[dict]], metric: str) -> dict[int, float]:
    out = {}
    for seed, rows in rows_by_seed.items():
        values = finite([r[metric] for r in rows])
        out[seed] = float(values.mean()) if values.size else math.nan
    return out


def _interval(values, seed: int) -> tuple[float, float, float]:
    stats = mean_ci(list(values), seed=seed)
    return (stats["mean"], stats["ci_low"], stats["ci_high"])


def _seed_bootstrap_iqm(per_seed_returns: list[list[float]], seed: int, n_bootstrap: int = 2000) -> tuple[float, float]:
    """95 % interval of the pooled IQM with whole seeds resampled (the seed is the unit)."""
    from eval.stats import iqm

    if len(per_seed_returns) < 2:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    stats = []
    for _ in range(n_bootstrap):
        pick = rng.integers(0, len(per_seed_returns), len(per_seed_returns))
        stats.append(iqm([v for i in pick for v in per_seed_returns[i]]))
    low, high = np.quantile(stats, [0.025, 0.975])
    return (float(low), float(high))


def _by_scenario(rows) -> dict[int, dict]:
    return {int(r["scenario_seed"]): r for r in rows}


class DamagedEvaluation(ValueError):
    """The baseline's evaluation cannot be reported, said in one line."""


def write_report(sweep_dir: Path, config, results: list[dict], *, command: str) -> dict:
    """Aggregate the trials' evaluation rows (see the module docstring).  A done trial whose
    evaluation is damaged is refused: its entry of ``results`` becomes failed, with the reason
    as its error; a damaged baseline raises ``DamagedEvaluation``."""
    # rows[(algo, training scenario set)][feature_set][training seed] = evaluation rows
    rows: dict[tuple[str, str], dict[str, dict[int, list[dict]]]] = {}
    baseline_problem = evaluation_problem(sweep_dir / "baseline" / "episodes.csv", config)
    if baseline_problem is not None:
        raise DamagedEvaluation(f"the rule-based baseline's evaluation is damaged: {baseline_problem}; run the sweep again")
    for r in results:
        if r["status"] != "done":
            continue
        path = sweep_dir / "trials" / r["id"] / "eval" / "episodes.csv"
        problem = evaluation_problem(path, config)
        if problem is not None:
            r.update(status="failed", error=f"damaged evaluation: {problem}; the next run of the sweep evaluates it again")
            continue
        rows.setdefault((r["algo"], r["scenarios"]), {}).setdefault(r["feature_set"], {})[int(r["seed"])] = _read_rows(path)
    baseline_rows = _read_rows(sweep_dir / "baseline" / "episodes.csv")
    baseline = {m: _interval([row[m] for row in baseline_rows], seed=0)[0] for m in REPORT_METRICS}

    table, paired = [], []
    for (algo, trained_on), by_fs in rows.items():
        for fs_index, fs in enumerate(config.feature_sets):
            if fs not in by_fs:
                continue
            seeds = sorted(by_fs[fs])
            for m_index, metric in enumerate(REPORT_METRICS):
                per_seed = _per_seed(by_fs[fs], metric)
                mean, low, high = _interval(per_seed.values(), seed=fs_index * 100 + m_index)
                table.append({"algo": algo, "trained_on": trained_on, "feature_set": fs, "features": "+".join(config.feature_sets[fs]), "seeds": len(seeds), "metric": metric, "mean": mean, "ci_low": low, "ci_high": high, "rule_based": baseline[metric]})
            # IQM over every (seed, episode) return, its interval from resampled seeds.
            per_seed_returns = [[row["episode_return"] for row in by_fs[fs][s]] for s in seeds]
            iqm_value = iqm_ci([v for returns in per_seed_returns for v in returns], seed=fs_index)["iqm"]
            low, high = _seed_bootstrap_iqm(per_seed_returns, seed=fs_index)
            table.append({"algo": algo, "trained_on": trained_on, "feature_set": fs, "features": "+".join(config.feature_sets[fs]), "seeds": len(seeds), "metric": "episode_return_iqm", "mean": iqm_value, "ci_low": low, "ci_high": high, "rule_based": math.nan})
            base_fs = config.baseline_feature_set
            if fs == base_fs or base_fs not in by_fs:
                continue
            common = sorted(set(by_fs[fs]) & set(by_fs[base_fs]))
            for m_index, metric in enumerate(REPORT_METRICS):
                mine, theirs = _per_seed(by_fs[fs], metric), _per_seed(by_fs[base_fs], metric)
                diffs = [mine[s] - theirs[s] for s in common]
                mean, low, high = _interval(diffs, seed=1000 + fs_index * 100 + m_index)
                a, b = [], []
                for s in common:
                    x, y = _by_scenario(by_fs[fs][s]), _by_scenario(by_fs[base_fs][s])
                    for scenario in sorted(set(x) & set(y)):
                        a.append(x[scenario][metric])
                        b.append(y[scenario][metric])
                p_better = probability_of_improvement(a, b, higher_is_better=METRICS[metric][2]) if a else math.nan
                paired.append({"algo": algo, "trained_on": trained_on, "feature_set": fs, "vs": base_fs, "metric": metric, "mean_difference": mean, "ci_low": low, "ci_high": high, "p_improvement": p_better, "seeds": len(common)})

    write_csv_atomic(sweep_dir / "ablation.csv", table)
    write_csv_atomic(sweep_dir / "ablation_paired.csv", paired)
    write_csv_atomic(sweep_dir / "trials.csv", [_trial_row(r) for r in results])
    if table:
        _plot(sweep_dir / "ablation.png", table, config, baseline)
    _write_markdown(sweep_dir / "report.md", config, results, table, paired, baseline, command)
    return {"table": table, "paired": paired}


def _trial_row(r: dict) -> dict:
    s = r.get("summary") or {}
    return {
        "id": r["id"], "feature_set": r["feature_set"], "algo": r["algo"], "scenarios": r["scenarios"], "seed": r["seed"], "status": r["status"],
        "error": r.get("error", ""), "seconds": r.get("seconds"), "episode_return": s.get("episode_return"), "loss_rate": s.get("lost"), "drop_rate": s.get("dropped"),
        "mean_grip_force_n": s.get("mean_grip_force_n"), "slip_distance_mm": s.get("slip_distance_mm"),
    }


def _fmt(v, digits=3) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def _write_markdown(path: Path, config, results, table, paired, baseline, command) -> None:
    done = [r for r in results if r["status"] == "done"]
    failed = [r for r in results if r["status"] != "done"]
    minutes = sum(r.get("seconds") or 0 for r in results) / 60
    lines = [
        f"# Ablation sweep `{config.name}`",
        "",
        f"`{command}`",
        "",
        f"{len(done)}/{len(results)} trials done ({minutes:.0f} trial-minutes). Each trial trains on `{'`, `'.join(config.scenario_sets)}` "
        f"({', '.join(f'{a}: {config.timesteps[a]} steps' for a in config.algos)}) and is evaluated on {config.eval_episodes} `{config.eval_scenarios}` "
        f"scenarios (seeds {config.eval_seed}-{config.eval_seed + config.eval_episodes - 1}, the same for every trial and for the rule-based controller).",
        "",
        "Values: the mean over training seeds of each trial's mean over its episodes, with a 95 % percentile-bootstrap interval over seeds "
        "(with 5 seeds such intervals are rough and tend to be narrow; no interval with fewer than 2).",
        "",
    ]
    if failed:
        lines += ["## Failed trials", ""] + [f"- `{r['id']}`: {r.get('error')}" for r in failed] + [""]
    for algo, trained_on in [(a, sc) for a in config.algos for sc in config.scenario_sets]:
        rows = [t for t in table if t["algo"] == algo and t["trained_on"] == trained_on]
        if not rows:
            continue
        sets = [fs for fs in config.feature_sets if any(t["feature_set"] == fs for t in rows)]
        title = algo.upper() + (f", trained on `{trained_on}`" if len(config.scenario_sets) > 1 else "")
        lines += [f"## {title}", "", "| feature set | seeds | " + " | ".join(REPORT_METRICS) + " |", "|---|---|" + "---|" * len(REPORT_METRICS)]
        for fs in sets:
            cells = []
            for metric in REPORT_METRICS:
                t = next(t for t in rows if t["feature_set"] == fs and t["metric"] == metric)
                digits = 1 if metric in ("episode_return", "reaction_time_ms") else 3
                cells.append(f"{_fmt(t['mean'], digits)} [{_fmt(t['ci_low'], digits)}, {_fmt(t['ci_high'], digits)}]")
            seeds = next(t["seeds"] for t in rows if t["feature_set"] == fs)
            lines.append(f"| `{fs}` | {seeds} | " + " | ".join(cells) + " |")
        lines.append("| rule-based controller | - | " + " | ".join(_fmt(baseline[m], 1 if m in ("episode_return", "reaction_time_ms") else 3) for m in REPORT_METRICS) + " |")
        lines.append("")
        diffs = [p for p in paired if p["algo"] == algo and p["trained_on"] == trained_on]
        if diffs:
            lines += [
                f"What each feature set changes against `{config.baseline_feature_set}` ({algo.upper()}, paired by seed and scenario): mean difference [95 % interval over seeds], P(better).",
                "",
                "| feature set | " + " | ".join(REPORT_METRICS) + " |",
                "|---|" + "---|" * len(REPORT_METRICS),
            ]
            for fs in sets:
                cells = []
                for metric in REPORT_METRICS:
                    p = next((p for p in diffs if p["feature_set"] == fs and p["metric"] == metric), None)
                    if p is None:
                        break
                    cells.append(f"{_fmt(p['mean_difference'])} [{_fmt(p['ci_low'])}, {_fmt(p['ci_high'])}], {_fmt(p['p_improvement'], 2)}")
                if cells:
                    lines.append(f"| `{fs}` | " + " | ".join(cells) + " |")
            lines.append("")
    lines += ["![](ablation.png)", "", "Files: `ablation.csv`, `ablation_paired.csv`, `trials.csv`, `trials/<id>/` (run folder, evaluation, result.json), `baseline/` (the rule-based controller).", ""]
    path.write_text("\n".join(lines))


def _plot(path: Path, table, config, baseline) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = ("episode_return", "lost", "mean_grip_force_n", "grip_change_n")
    fig, axes = plt.subplots(1, len(shown), figsize=(4.2 * len(shown), 4.2))
    sets = list(config.feature_sets)
    combos = [(a, sc) for a in config.algos for sc in config.scenario_sets if any(t["algo"] == a and t["trained_on"] == sc for t in table)]
    width = 0.8 / max(1, len(combos))
    for ax, metric in zip(axes, shown):
        for k, (algo, trained_on) in enumerate(combos):
            x, y, lo, hi = [], [], [], []
            for i, fs in enumerate(sets):
                t = next((t for t in table if t["algo"] == algo and t["trained_on"] == trained_on and t["feature_set"] == fs and t["metric"] == metric), None)
                if t is None or not math.isfinite(t["mean"]):
                    continue
                x.append(i + (k - (len(combos) - 1) / 2) * width)
                y.append(t["mean"])
                lo.append(t["mean"] - t["ci_low"] if math.isfinite(t["ci_low"]) else 0.0)
                hi.append(t["ci_high"] - t["mean"] if math.isfinite(t["ci_high"]) else 0.0)
            label = algo.upper() + (f" ({trained_on})" if len(config.scenario_sets) > 1 else "")
            ax.bar(x, y, width, yerr=[lo, hi], capsize=3, label=label, alpha=0.85)
        if math.isfinite(baseline[metric]):
            ax.axhline(baseline[metric], color="k", ls="--", lw=1, label="rule-based")
        ax.set_xticks(range(len(sets)), sets, rotation=30, ha="right", fontsize=8)
        ax.set_title(RATE_LABELS.get(metric, metric.replace("_", " ")), fontsize=10)
    axes[0].legend(fontsize=8)
    fig.suptitle("Feature-set ablation: mean over seeds, 95 % bootstrap interval over seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
