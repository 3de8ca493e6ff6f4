"""The evaluator: policies on paired scenarios, their statistics, a report and its files.

:func:`evaluate` is what ``python -m eval``, ``python -m train.default_job`` and the
sweeps (``train.sweep``) call.  It writes into ``out``:

    episodes.csv, episodes.parquet   one row per policy and episode (eval.episodes.EPISODE_COLUMNS)
    summary.csv                      one row per policy: metric means, 95 % intervals, return IQM
    paired.csv                       each policy minus the baseline, per metric (and per group)
    groups.csv                       the per-policy aggregates by material, cup class and disturbance
    summary.json                     all of the above and P(row beats column)
    report.md, traces.png, metrics.png, tradeoff.png, videos/
    policies/<policy>.json           each policy's rows, reused when the same command runs again
    run.json                         command, commit, versions, seeds, failures

A policy that cannot be loaded or fails is reported (one line, and in ``run.json``) and
the others are still evaluated and written.
"""

from __future__ import annotations

import hashlib
import json
import platform
from dataclasses import dataclass, field
from pathlib import Path

from envs.cli import error, git_commit, json_safe, package_versions, safe_name, write_atomic, write_csv_atomic, write_json_atomic
from eval.episodes import EPISODE_COLUMNS, run_episodes, run_episodes_parallel
from eval.policies import PRETRAINED_FOLDERS, LoadOptions, PolicyError, load_policy, pretrained_dir
from eval.summary import grouped, paired_comparisons, policy_summary, win_probabilities

DEFAULT_BASELINE = "rule-based"


@dataclass
class Evaluation:
    summaries: dict[str, dict] = field(default_factory=dict)
    rows: dict[str, list[dict]] = field(default_factory=dict)
    pairs: list[dict] = field(default_factory=list)
    failures: dict[str, str] = field(default_factory=dict)
    output_errors: dict[str, str] = field(default_factory=dict)  # figures or videos that could not be written


def _fingerprint(spec: str) -> str:
    """Identifies a policy's files, so cached rows are reused only for the same model."""
    path = pretrained_dir(spec) if spec in PRETRAINED_FOLDERS else Path(spec)
    parts = [spec]
    if path.exists():
        folder = path.parent if path.is_file() else path
        files = sorted(p for p in folder.glob("**/*") if p.is_file() and p.suffix in (".zip", ".npz", ".pkl", ".yml"))
        parts += [f"{p.name}:{p.stat().st_size}:{int(p.stat().st_mtime)}" for p in files]
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:16]


def evaluate(
    policy_specs: list[str],
    *,
    scenarios: str,
    episodes: int,
    seed: int,
    out: Path,
    baseline: str = DEFAULT_BASELINE,
    video: int = 0,
    trace_episodes: int = 3,
    figures: bool = True,
    workers: int = 1,
    env_kwargs: dict | None = None,
    load_options: LoadOptions = LoadOptions(),
    progress=None,
    command: str = "",
) -> Evaluation:
    """Evaluate ``policy_specs`` on ``episodes`` scenarios of ``scenarios`` from seed ``seed``;
    ``env_kwargs`` set the evaluation's environment options for every policy, and
    ``load_options`` how trained policies are read (``eval.episodes.LoadOptions``)."""
    env_kwargs = dict(env_kwargs or {})
    out.mkdir(parents=True, exist_ok=True)
    (out / "policies").mkdir(exist_ok=True)
    seeds = [seed + i for i in range(episodes)]
    result = Evaluation()
    commit = git_commit()
    packages = package_versions(("prosgrasp", "stable-baselines3", "torch", "gymnasium", "mujoco", "numpy"))
    code_version = {"git_commit": commit, **packages}
    meta = {
        "command": command,
        "status": "running",
        "scenarios": scenarios,
        "episodes": episodes,
        "first_seed": seed,
        "baseline": baseline,
        "policies": list(policy_specs),
        "env_kwargs": env_kwargs,
        "features": list(load_options.features) if load_options.features else None,
        "trust_pickle": load_options.trust_pickle,
        "git_commit": commit,
        "python": platform.python_version(),
        "packages": packages,
    }
    # Written first, so that the folder says from the start which command and run it holds.
    write_json_atomic(out / "run.json", meta)
    loaded = _run_policies(policy_specs, result, scenarios, seeds, out, workers, env_kwargs, load_options, code_version, progress)

    all_rows = [r for rows in result.rows.values() for r in rows]
    write_csv_atomic(out / "episodes.csv", all_rows, EPISODE_COLUMNS)
    _write_parquet(out / "episodes.parquet", all_rows)
    for name, rows in result.rows.items():
        result.summaries[name] = policy_summary(rows, seed=seed)
    write_csv_atomic(out / "summary.csv", [{"policy": n, **s} for n, s in result.summaries.items()])
    result.pairs = paired_comparisons(result.rows, baseline, seed=seed)
    group_summaries, group_pairs = grouped(result.rows, baseline, seed=seed)
    write_csv_atomic(out / "paired.csv", [{"group_by": "all", "group": "all", **r} for r in result.pairs] + group_pairs)
    write_csv_atomic(out / "groups.csv", group_summaries)
    wins = win_probabilities(result.rows) if result.rows else {}

    figure_files, video_files, output_errors = [], [], result.output_errors
    if figures and result.rows:
        figure_files = _write_figures(result, group_summaries, loaded, scenarios, trace_episodes, env_kwargs, out, output_errors)
    if video and result.rows:
        video_files = _write_videos(result, loaded, scenarios, seeds[:video], env_kwargs, out, output_errors)

    meta.update(status="done", failures=result.failures, output_errors=output_errors)
    write_json_atomic(out / "run.json", meta)
    summary = {"meta": meta, "policies": result.summaries, "paired": result.pairs, "win_probability_return": wins, "groups": group_summaries, "group_paired": group_pairs}
    write_json_atomic(out / "summary.json", json_safe(summary))
    from eval import report

    report.write_markdown(
        out / "report.md", command=command, meta=meta, summaries=result.summaries, pairs=result.pairs, wins=wins,
        group_summaries=group_summaries, group_pairs=group_pairs, failures=result.failures, figures=figure_files, videos=video_files,
    )
    return result


def _run_policies(policy_specs, result, scenarios, seeds, out, workers, env_kwargs, load_options, code_version, progress) -> dict:
    """Each policy's episode rows into ``result`` (reused from ``out/policies`` where the
    same policy files, options and code made them); returns the policies that loaded."""
    loaded = {}
    for spec in policy_specs:
        try:
            policy = load_policy(spec, load_options)
        except PolicyError as exc:
            result.failures[spec] = str(exc)
            error(str(exc))
            continue
        loaded[spec] = policy
        cache = out / "policies" / f"{safe_name(spec, 'policy')}.json"
        # Reused rows must come from the same policy files, options and code.
        key = {"spec": spec, "fingerprint": _fingerprint(spec), "scenarios": scenarios, "seeds": [seeds[0], len(seeds)], "env_kwargs": env_kwargs,
               "features": list(load_options.features or []), "code": code_version}
        if cache.exists():
            try:
                cached = json.loads(cache.read_text())
            except (OSError, json.JSONDecodeError):
                cached = {}
            # Rows that lack a column (written before it existed, by a copy without a git commit) are stale.
            rows = cached.get("rows") if cached.get("key") == key else None
            if isinstance(rows, list) and rows and all(isinstance(r, dict) and set(EPISODE_COLUMNS) <= set(r) for r in rows):
                result.rows[spec] = rows
                print(f"{spec}: reusing its {len(seeds)} episodes from {cache}")
                continue
        try:
            if workers > 1 and len(seeds) > 1:
                rows = run_episodes_parallel(spec, scenarios, seeds, workers, env_kwargs=env_kwargs, options=load_options, progress=progress)
            else:
                rows, _ = run_episodes(policy, scenarios, seeds, env_kwargs=env_kwargs, progress=progress)
        except Exception as exc:  # a policy that breaks mid-run must not lose the others
            result.failures[spec] = f"failed during its episodes: {type(exc).__name__}: {exc}"
            error(f"{spec} {result.failures[spec]}")
            continue
        rows = json_safe(rows)
        result.rows[spec] = rows
        text = json.dumps({"key": key, "rows": rows})
        write_atomic(cache, lambda fh: fh.write(text))
    return loaded


def _write_figures(result, group_summaries, loaded, scenarios, trace_episodes, env_kwargs, out, output_errors) -> list[str]:
    """The figures; the tables are written already, so one that fails is recorded in
    ``output_errors``, not fatal.  Returns the names written."""
    from eval import report

    written = []
    plots = {
        "metrics.png": lambda: report.plot_metrics(result.summaries, out / "metrics.png"),
        "tradeoff.png": lambda: report.plot_tradeoff(result.summaries, group_summaries, out / "tradeoff.png"),
    }

    def traces_figure():
        trace_seeds = _informative_seeds(result.rows, trace_episodes)
        runs = {name: run_episodes(loaded[name], scenarios, trace_seeds, env_kwargs=env_kwargs, trace_seeds=trace_seeds) for name in result.rows}
        # The rows of the very episodes traced say which dropped or crushed the cup.
        report.plot_traces({n: r[1] for n, r in runs.items()}, trace_seeds, out / "traces.png", rows={n: r[0] for n, r in runs.items()})

    plots = {"traces.png": traces_figure, **plots}
    for name, make in plots.items():
        try:
            make()
            written.append(name)
        except Exception as exc:
            output_errors[name] = f"{type(exc).__name__}: {exc}"
            error(f"{name} not written: {output_errors[name]}")
    return written


def _write_videos(result, loaded, scenarios, video_seeds, env_kwargs, out, output_errors) -> list[str]:
    """A video per policy and scenario of ``video_seeds``; one that fails is recorded in
    ``output_errors``.  Returns the paths written, relative to ``out``."""
    from eval.video import record_episode

    written = []
    for name in result.rows:
        for s in video_seeds:
            target = out / "videos" / f"{safe_name(name, 'policy')}_seed{s}.mp4"
            try:
                record_episode(loaded[name], scenarios, s, target, env_kwargs=env_kwargs)
                written.append(str(target.relative_to(out)))
            except Exception as exc:  # no EGL, no ffmpeg: say so, keep the rest
                output_errors[str(target.relative_to(out))] = f"{type(exc).__name__}: {exc}"
                error(f"{target} not written: {output_errors[str(target.relative_to(out))]}")
    return written


def _informative_seeds(rows_by_policy: dict[str, list[dict]], count: int) -> list[int]:
    """The scenarios where the policies' slip distances differ most (a drop counts as 20 mm)."""
    per_seed: dict[int, list[float]] = {}
    for rows in rows_by_policy.values():
        for r in rows:
            per_seed.setdefault(int(r["scenario_seed"]), []).append(20.0 if r["dropped"] else float(r["slip_distance_mm"]))
    spread = sorted(per_seed, key=lambda s: (-(max(per_seed[s]) - min(per_seed[s])), s))
    return sorted(spread[:count])


def _write_parquet(path: Path, rows: list[dict]) -> None:
    import pandas as pd

    frame = pd.DataFrame(rows, columns=list(EPISODE_COLUMNS))
    frame.to_parquet(path, index=False)
