"""The front between a gentle held-out grip and the stress cups kept, over many evaluations:
each policy's held-out grip against the papers' controller's on the same scenarios, beside the
stress cups it loses.

    python -m eval.front EVAL_FOLDER... --out runs/front

Each ``EVAL_FOLDER`` is what ``python -m eval`` wrote (its ``summary.json``) on ``heldout`` or
``stress``. A policy evaluated on both sets, on the same number of episodes from the same first
seed, is one point, measured against the rule-based controller on the same scenarios (from any of
the folders: it is deterministic, and two folders whose controllers differ there are refused):

- x: its held-out mean grip force over the controller's,
- y: its stress cups lost (dropped or crushed) minus the controller's, in points,
- colour: its held-out cups lost.

Issue 19's corner (at most 0.6 of the controller's grip, fewer stress cups lost than it) is
shaded; the second panel puts the held-out median of grip over holding force on x, with the band
1.2-1.6 shaded. ``OUT/front.csv`` holds the points (numbered as in the figure), ``OUT/front.png``
the figure, ``OUT/run.json`` the command. Nothing is simulated: the folders are read as JSON.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from envs.cli import USAGE_ERROR, ArgumentParser, OutputFolder, error, git_commit, run_command, write_csv_atomic, write_json_atomic

BASELINE = "rule-based"
SETS = ("heldout", "stress")
GRIP_RATIO_ASKED = 0.6  # issue 19: held-out mean grip at most 0.6 of the controller's
MARGIN_BAND = (1.2, 1.6)  # issue 19: held-out median grip over holding force
COLUMNS = (
    "point", "policy", "episodes", "first_seed", "heldout_lost", "heldout_lost_controller", "heldout_grip_ratio",
    "heldout_margin_median", "heldout_return", "stress_lost", "stress_lost_controller", "stress_lost_minus_controller_points",
    "heldout_folder", "stress_folder",
)


class FrontError(ValueError):
    """A folder that is not an evaluation this can read; the message names it."""


def read_evaluation(folder: Path) -> dict:
    """``folder/summary.json``'s scenario set, episodes, first seed and per-policy summaries."""
    path = folder / "summary.json"
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise FrontError(f"{folder} holds no summary.json: pass folders that python -m eval wrote") from None
    except (OSError, ValueError) as exc:
        raise FrontError(f"{path} is not readable JSON ({exc})") from None
    meta, policies = (data.get("meta"), data.get("policies")) if isinstance(data, dict) else (None, None)
    if not isinstance(meta, dict) or not isinstance(policies, dict):
        raise FrontError(f"{path} has no meta and policies: pass folders that python -m eval wrote")
    if meta.get("scenarios") not in SETS:
        raise FrontError(f"{folder} evaluates {meta.get('scenarios')!r}; only {' and '.join(SETS)} evaluations make the front")
    return {"folder": str(folder), "scenarios": meta["scenarios"], "episodes": meta.get("episodes"), "first_seed": meta.get("first_seed"), "policies": policies}


def controllers(evaluations: list[dict]) -> dict[tuple, dict]:
    """The controller's summary per (scenario set, episodes, first seed), checked to agree."""
    found: dict[tuple, tuple[str, dict]] = {}
    for ev in evaluations:
        summary = ev["policies"].get(BASELINE)
        if summary is None:
            continue
        key = (ev["scenarios"], ev["episodes"], ev["first_seed"])
        first = found.setdefault(key, (ev["folder"], summary))
        if any(first[1].get(m) != summary.get(m) for m in ("lost", "mean_grip_force_n")):
            raise FrontError(f"{first[0]} and {ev['folder']} hold different {BASELINE} results on the same scenarios (another version?): pass one of them")
    return {key: summary for key, (_, summary) in found.items()}


def front_points(evaluations: list[dict]) -> list[dict]:
    """One row per policy (other than the controller) evaluated on both sets with the same
    episodes and first seed; a policy met in several folders of one set keeps the first."""
    base = controllers(evaluations)
    found: dict[tuple, dict[str, dict]] = {}
    for ev in evaluations:
        for name, summary in ev["policies"].items():
            if name != BASELINE:
                found.setdefault((name, ev["episodes"], ev["first_seed"]), {}).setdefault(ev["scenarios"], {"ev": ev, "s": summary})
    rows = []
    for (name, episodes, first_seed), by_set in found.items():
        if set(by_set) != set(SETS):
            continue
        missing = [s for s in SETS if (s, episodes, first_seed) not in base]
        if missing:
            raise FrontError(f"no {BASELINE} evaluation on {missing[0]} with {episodes} episodes from seed {first_seed} among the folders, for {name}: add one")
        held, stress = by_set["heldout"], by_set["stress"]
        held_base, stress_base = base[("heldout", episodes, first_seed)], base[("stress", episodes, first_seed)]
        rows.append({
            "point": len(rows) + 1, "policy": name, "episodes": episodes, "first_seed": first_seed,
            "heldout_lost": held["s"]["lost"], "heldout_lost_controller": held_base["lost"],
            "heldout_grip_ratio": held["s"]["mean_grip_force_n"] / held_base["mean_grip_force_n"],
            "heldout_margin_median": held["s"]["safety_margin_median"], "heldout_return": held["s"]["episode_return"],
            "stress_lost": stress["s"]["lost"], "stress_lost_controller": stress_base["lost"],
            "stress_lost_minus_controller_points": 100.0 * (stress["s"]["lost"] - stress_base["lost"]),
            "heldout_folder": held["ev"]["folder"], "stress_folder": stress["ev"]["folder"],
        })
    return rows


def front_figure(rows: list[dict]):
    """Two panels: held-out grip ratio, and held-out median margin, against the stress points."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.6), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    y = [r["stress_lost_minus_controller_points"] for r in rows]
    lost = [100.0 * r["heldout_lost"] for r in rows]
    for ax, key, label in ((axes[0], "heldout_grip_ratio", "held-out mean grip / controller's"), (axes[1], "heldout_margin_median", "held-out median grip / holding force")):
        x = [r[key] for r in rows]
        ax.axhline(0.0, color="0.3", lw=1)
        points = ax.scatter(x, y, c=lost, cmap="viridis_r", s=36, edgecolors="k", linewidths=0.4)
        for r, xi, yi in zip(rows, x, y):
            ax.annotate(str(r["point"]), (xi, yi), xytext=(3, 3), textcoords="offset points", fontsize=7)
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    # What issue 19 asks for: grip at most 0.6 of the controller's (or the margin band), and
    # fewer stress cups lost than the controller.
    low, high = axes[0].get_ylim()
    x0, x1 = axes[0].get_xlim()
    x0 = min(x0, GRIP_RATIO_ASKED - 0.05)
    axes[0].fill_between([x0, GRIP_RATIO_ASKED], low, 0.0, color="tab:green", alpha=0.12, label="asked")
    axes[1].fill_between(MARGIN_BAND, low, 0.0, color="tab:green", alpha=0.12)
    axes[0].set_xlim(x0, x1)
    axes[0].set_ylim(low, high)
    axes[0].set_ylabel("stress cups lost - controller's (points)")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.colorbar(points, ax=axes, label="held-out cups lost (%)")
    fig.suptitle("Each point a policy on the same held-out and stress scenarios as the controller (numbers: front.csv)", fontsize=10)
    return fig


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = ArgumentParser(prog="python -m eval.front", description=__doc__.split("\n\n")[0])
    p.add_argument("folders", nargs="+", type=Path, metavar="EVAL_FOLDER", help="python -m eval output folders on heldout or stress; the rule-based controller must be in one folder of each set")
    p.add_argument("--out", type=Path, required=True, help="output folder: front.csv, front.png, run.json")
    args = p.parse_args(argv)
    try:
        rows = front_points([read_evaluation(folder) for folder in args.folders])
    except FrontError as exc:
        return error(str(exc))
    if not rows:
        return error("no policy is evaluated on both heldout and stress with the same --episodes and --seed among these folders")
    folder = OutputFolder.claim(args.out, "python -m eval.front", {"folders": [str(f) for f in args.folders]})
    if folder is None:
        return USAGE_ERROR
    with folder:
        record = {"command": "python -m eval.front " + " ".join(argv), "folders": [str(f) for f in args.folders], "git_commit": git_commit()}
        write_csv_atomic(args.out / "front.csv", rows, COLUMNS)
        front_figure(rows).savefig(args.out / "front.png", dpi=110)
        write_json_atomic(args.out / "run.json", {**record, "status": "done", "points": len(rows)})
    print(f"{len(rows)} points: wrote {args.out / 'front.csv'} and {args.out / 'front.png'}")
    return 0


if __name__ == "__main__":
    run_command(main)
