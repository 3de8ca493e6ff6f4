"""Cups lost, grip and margin per policy and group, from evaluations already run: their
``episodes.csv``, grouped by cup class (default), material, disturbance or the strongest knock.

    python -m eval.groups results/eval_default/episodes.csv [more episodes.csv ...] [--by cup_class] [--out groups.csv]

A cup's class is its material and where its mass lies against ``train``'s range
(``envs.scenarios.cup_class``: ``paper heavy``); files written before ``python -m eval`` had
the ``cup_class`` column get it from their ``material`` and ``mass_kg``.  ``--by knock`` groups by
the episode's strongest knock (``max_impulse_n``) in bins of ``KNOCK_BIN_N``, ``16-18 N``, or
``no knock``.  A policy's episode met in two files with the same results (the controller beside
two runs) counts once; with different ones (another scenario set or other options) the files are
refused.  Per policy and group:
the episodes, the cups lost, dropped and crushed (counts), the mean of the episodes' mean grip
force (N) and the median of their mean grip over the holding force (``safety_margin``), as
``python -m eval`` summarises them.  Nothing is simulated.
"""

from __future__ import annotations

import csv
import statistics
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error, write_csv_atomic
from envs.scenarios import cup_class

GROUPS = ("cup_class", "material", "disturbance", "knock")
KNOCK_BIN_N = 2.0  # the striker's force in stress spans 4-18 N: seven bins
NEEDED = ("policy", "scenario_seed", "material", "mass_kg", "disturbance", "dropped", "crushed", "lost", "mean_grip_force_n", "safety_margin")
COLUMNS = ("policy", "group", "episodes", "lost", "dropped", "crushed", "mean_grip_force_n", "safety_margin_median")


class GroupsError(ValueError):
    """An unreadable or foreign file, said in one line."""


def read_episodes(path: Path) -> list[dict]:
    """``path``'s rows, with ``cup_class`` filled in where the file predates it, ``file`` naming
    ``path``, and the counts and forces checked to be numbers."""
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in NEEDED if c not in (reader.fieldnames or [])]
            if missing:
                raise GroupsError(f"{path} lacks the column(s) {', '.join(missing)}: pass an episodes.csv that python -m eval wrote")
            rows = list(reader)
    except FileNotFoundError:
        raise GroupsError(f"{path} does not exist: pass an episodes.csv that python -m eval wrote") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise GroupsError(f"{path} is not a readable CSV ({exc})") from None
    if not rows:
        raise GroupsError(f"{path} holds no episodes")
    for line, row in enumerate(rows, start=2):
        for column in ("mass_kg", "mean_grip_force_n", "safety_margin"):
            try:
                float(row[column])
            except (TypeError, ValueError):
                raise GroupsError(f"{path} line {line}: {column} must be a number, got {row[column]!r}") from None
        if not row.get("cup_class"):
            try:
                row["cup_class"] = cup_class(row["material"], float(row["mass_kg"]))
            except KeyError:
                raise GroupsError(f"{path} line {line}: material {row['material']!r} has no cup class (metal, plastic or paper)") from None
        row["file"] = str(path)
    return rows


def unique_episodes(rows: list[dict]) -> list[dict]:
    """``rows`` less repeats of a policy's episode with the same results, as two evaluations of one
    policy on the same scenarios hold (the controller beside two runs); an episode of the same
    policy, seed and cup with other results is refused, naming both files."""
    seen: dict[tuple, dict] = {}
    out = []
    for row in rows:
        key = (row["policy"], row["scenario_seed"], row["material"], row["mass_kg"])
        first = seen.setdefault(key, row)
        if first is row:
            out.append(row)
        elif any(first[c] != row[c] for c in NEEDED):
            raise GroupsError(
                f"{first['file']} and {row['file']} hold {row['policy']}'s episode of seed {row['scenario_seed']} with different results "
                "(another scenario set or other options): group them one at a time"
            )
    return out


def knock_bin(max_impulse_n: float) -> str:
    """The bin of an episode's strongest knock: ``"16-18 N"`` (lower edge in, upper out), zero-padded
    so that the bins sort in order; ``"no knock"`` where nothing struck the cup."""
    if not max_impulse_n > 0:
        return "no knock"
    low = int(max_impulse_n // KNOCK_BIN_N * KNOCK_BIN_N)
    return f"{low:02d}-{low + int(KNOCK_BIN_N):02d} N"


def with_knock_bins(rows: list[dict]) -> list[dict]:
    """``rows`` with ``knock`` set from ``max_impulse_n`` (``knock_bin``); a file without that column,
    or a value that is not a number, is a ``GroupsError``."""
    for row in rows:
        value = row.get("max_impulse_n")
        if value is None:
            raise GroupsError(f"{row['file']} lacks the column max_impulse_n: --by knock needs an episodes.csv that python -m eval wrote")
        try:
            row["knock"] = knock_bin(float(value) if value != "" else 0.0)
        except ValueError:
            raise GroupsError(f"{row['file']}: max_impulse_n must be a number, got {value!r}") from None
    return rows


def group_table(rows: list[dict], by: str) -> list[dict]:
    """One row per policy and group (``COLUMNS``), policies in first-seen order, groups sorted."""
    cells: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        cells.setdefault((row["policy"], row[by]), []).append(row)
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    out = []
    for (policy, group), members in sorted(cells.items(), key=lambda kv: (policies.index(kv[0][0]), kv[0][1])):
        count = lambda column: sum(m[column] == "True" for m in members)  # noqa: E731
        out.append({
            "policy": policy, "group": group, "episodes": len(members), "lost": count("lost"), "dropped": count("dropped"),
            "crushed": count("crushed"), "mean_grip_force_n": statistics.fmean(float(m["mean_grip_force_n"]) for m in members),
            "safety_margin_median": statistics.median(float(m["safety_margin"]) for m in members),
        })  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = ArgumentParser(prog="python -m eval.groups", description=__doc__.split("\n\n")[0])
    parser.add_argument("episodes", nargs="+", type=Path, help="episodes.csv files that python -m eval wrote")
    parser.add_argument("--by", default="cup_class", choices=GROUPS, help="what to group the episodes by (knock: the strongest knock, in bins of 2 N)")
    parser.add_argument("--out", type=Path, default=None, help="also write the table to this CSV file")
    args = parser.parse_args(argv)
    if args.out is not None and args.out.exists():
        return error(f"--out {args.out} exists: give a new file")
    try:
        rows = unique_episodes([row for path in args.episodes for row in read_episodes(path)])
        if args.by == "knock":
            rows = with_knock_bins(rows)
    except GroupsError as exc:
        return error(str(exc))
    table = group_table(rows, args.by)
    width = max(len(r["policy"][-32:]) for r in table)
    print(f"{'policy':<{width}} {args.by:<16} {'n':>5} {'lost':>5} {'dropped':>7} {'crushed':>7} {'grip N':>7} {'grip/holding':>12}")
    for r in table:
        print(
            f"{r['policy'][-32:]:<{width}} {r['group']:<16} {r['episodes']:>5} {r['lost']:>5} {r['dropped']:>7} {r['crushed']:>7} "
            f"{r['mean_grip_force_n']:>7.2f} {r['safety_margin_median']:>12.2f}"
        )
    if args.out is not None:
        write_csv_atomic(args.out, table)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
