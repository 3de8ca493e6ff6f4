"""Which cups need more grip than the human margin, and how low a median margin can keep them:
the margin oracle per class of cup.

    python -m eval.experiments.margin_classes --scenarios heldout --episodes 1000 --seed 1000000 --out results/margin_classes_heldout

Runs the margin oracle (``eval.experiments.margin_oracle``: at every step a grip of ``margin``
times the true holding force, which no policy is told) at each of ``--margins`` on the same
scenarios, and sorts the cups into classes (``envs.scenarios.cup_class``): material, and whether
the mass lies below, inside or above ``train``'s range for that material (``paper light``,
``paper train``, ``paper heavy``).  A striker's knock
loads the pads by its own force, not by the cup's weight, so a light cup needs a larger multiple
of its holding force than a heavy one, and a paper wall buckles (``envs.cups``) under a knock
more often when it is held loosely.  The table says, per class and margin, how many cups are lost.

Then the class oracle: one margin from the grid per class, chosen to give the lowest median over
episodes of each episode's mean grip over its holding force (``python -m eval``'s
``safety_margin``) while losing at most ``budget`` cups in all, for each of ``--budgets``
(ties: fewer cups lost, then less mean grip).  It searches every choice once, so it refuses more than
``MAX_CHOICES`` of them.  It knows the holding force and the class, so it is a reference for what
a policy could reach, not a bound: a policy that reacts to a slip can keep a cup that a fixed
margin loses.

``OUT/margin_classes.json``: per class and margin the cups lost, dropped and crushed and the
mean grip; per budget the class margins, the cups lost, the median margin and the mean grip.
``OUT/episodes.csv``: one row per margin and scenario.
"""

from __future__ import annotations

import csv
import itertools
import sys
from pathlib import Path

import numpy as np

from envs.scenarios import SCENARIO_SETS, cup_class, train_mass_range_kg
from eval.experiments.margin_oracle import DEFAULT_MARGINS, oracle_episodes
from eval.experiments.scripted import episode_error, episode_parser, numbers, run_in_folder
from envs.cli import error

DEFAULT_CLASS_MARGINS = (*DEFAULT_MARGINS[1:], 2.5, 3.0)  # 1.0 drops most cups (results/margin_oracle)
DEFAULT_BUDGETS = (0, 1, 2, 5, 10, 20)
MAX_CHOICES = 2_000_000  # margins ** classes the search may try (about 35 s on 1000 episodes)
EPISODE_COLUMNS = ("margin", "scenario_seed", "material", "mass_kg", "cup_class", "dropped", "crushed", "lost", "mean_grip_force_n", "safety_margin")


def set_classes(scenarios: str) -> set[str]:
    """The cup classes (``envs.scenarios.cup_class``) that the scenario set's masses can fall in:
    each mass range's overlap with ``train``'s range for its material."""
    from envs.scenarios import PAPER_OBJECTS

    spec = SCENARIO_SETS[scenarios]
    if spec.paper_objects:
        return {cup_class(material, mass) for material, _, mass, _ in PAPER_OBJECTS}
    classes = set()
    for material, ranges in spec.mass_kg.items():
        low, high = train_mass_range_kg(material)
        for lo, hi in ranges:
            classes |= {f"{material} light"} if lo < low else set()
            classes |= {f"{material} heavy"} if hi > high else set()
            classes |= {f"{material} train"} if lo <= high and hi >= low else set()
    return classes


def class_table(rows: list[dict]) -> dict[str, dict[float, list[dict]]]:
    """``rows`` (``oracle_episodes``' rows, several margins) by class (``"paper heavy"``) and margin."""
    table: dict[str, dict[float, list[dict]]] = {}
    for r in rows:
        table.setdefault(r["cup_class"], {}).setdefault(r["margin"], []).append(r)
    return dict(sorted(table.items()))


def best_class_margins(table: dict[str, dict[float, list[dict]]], budgets) -> list[dict | None]:
    """Per budget, the margin per class with the lowest median ``safety_margin`` over all the
    episodes that loses at most that many cups (ties: fewer lost, then less mean grip), or None
    if none does; one pass over every choice.  Every class must hold the same scenarios at every
    margin."""
    classes = list(table)
    options = []  # per class: (margin, lost, safety margins, grip sum, steps)
    for c in classes:
        options.append([
            (m, sum(r["lost"] for r in rows), np.array([r["safety_margin"] for r in rows]),
             sum(r["grip_sum_n"] for r in rows), sum(r["steps"] for r in rows))
            for m, rows in sorted(table[c].items())
        ])  # fmt: skip
    budgets = [int(b) for b in budgets]
    best: dict[int, tuple] = {}
    for choice in itertools.product(*options):
        lost = sum(o[1] for o in choice)
        within = [b for b in budgets if lost <= b]
        if not within:
            continue
        median = float(np.median(np.concatenate([o[2] for o in choice])))
        key = (median, lost, sum(o[3] for o in choice) / sum(o[4] for o in choice))
        for b in within:
            if b not in best or key < best[b][0]:
                best[b] = (key, choice)
    out = []
    for b in budgets:
        if b not in best:
            out.append(None)
            continue
        (median, lost, grip), choice = best[b]
        out.append({"budget": b, "lost": lost, "median_safety_margin": median, "mean_grip_force_n": grip, "margins": {c: o[0] for c, o in zip(classes, choice)}})
    return out


def class_summary(table: dict[str, dict[float, list[dict]]]) -> list[dict]:
    """Per class: its episodes, and per margin the cups lost, dropped and crushed and the mean grip (N)."""
    out = []
    for c, by_margin in table.items():
        rows = next(iter(by_margin.values()))
        out.append({
            "class": c, "episodes": len(rows),
            "by_margin": [{
                "margin": m, "lost": sum(r["lost"] for r in rs), "dropped": sum(r["dropped"] for r in rs), "crushed": sum(r["crushed"] for r in rs),
                "mean_grip_force_n": sum(r["grip_sum_n"] for r in rs) / sum(r["steps"] for r in rs),
            } for m, rs in sorted(by_margin.items())],
        })  # fmt: skip
    return out


def print_table(summary: list[dict]) -> None:
    margins = [b["margin"] for b in summary[0]["by_margin"]]
    print(f"{'cups lost':<16} {'n':>5} " + " ".join(f"{m:>6.2f}" for m in margins))
    for c in summary:
        print(f"{c['class']:<16} {c['episodes']:>5} " + " ".join(f"{b['lost']:>6d}" for b in c["by_margin"]))


def write_episodes(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=EPISODE_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = episode_parser("margin_classes", __doc__, "heldout")
    p.add_argument("--margins", default=",".join(map(str, DEFAULT_CLASS_MARGINS)), help="comma-separated grip margins over the holding force, each > 0")
    p.add_argument("--budgets", default=",".join(map(str, DEFAULT_BUDGETS)), help="comma-separated numbers of lost cups (integers >= 0), one class oracle each")
    args = p.parse_args(argv)
    margins, budgets = numbers(args.margins), numbers(args.budgets)
    if message := episode_error(args):
        return error(message)
    if not margins or min(margins) <= 0 or len(set(margins)) != len(margins):
        return error(f"--margins must be distinct comma-separated numbers > 0, got {args.margins!r}")
    if not budgets or any(b != int(b) for b in budgets):
        return error(f"--budgets must be comma-separated integers >= 0 (cups lost), got {args.budgets!r}")
    classes = set_classes(args.scenarios)
    if len(margins) ** len(classes) > MAX_CHOICES:
        most = int(MAX_CHOICES ** (1 / len(classes)) + 1e-9)
        return error(f"--margins: {len(margins)} margins for the {len(classes)} classes of {args.scenarios} give more than {MAX_CHOICES} choices to search; give at most {most}")
    rows: list[dict] = []

    def run_one(margin, seeds):
        episodes = oracle_episodes(margin, args.scenarios, seeds)
        for r in episodes:
            r["cup_class"] = cup_class(r["material"], r["mass_kg"])
        rows.extend(episodes)
        print(f"margin {margin:.2f}: lost {sum(r['lost'] for r in episodes)} of {len(episodes)}")
        return margin

    def finish(_, out: Path) -> dict:
        table = class_table(rows)
        summary = class_summary(table)
        print_table(summary)
        results = [r or {"budget": int(b), "lost": None} for b, r in zip(budgets, best_class_margins(table, budgets))]
        for r in results:
            if r["lost"] is None:
                print(f"at most {r['budget']} lost: no choice of these margins")
            else:
                chosen = ", ".join(f"{c} {m:g}" for c, m in r["margins"].items())
                print(f"at most {r['budget']} lost: {r['lost']} lost, median margin {r['median_safety_margin']:.3f}, grip {r['mean_grip_force_n']:.2f} N ({chosen})")
        write_episodes(out / "episodes.csv", rows)
        return {"margins": margins, "classes": summary, "budgets": results}

    return run_in_folder("margin_classes", argv, args, margins, run_one, "margins", finish=finish)


if __name__ == "__main__":
    sys.exit(main())
