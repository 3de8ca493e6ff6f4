"""Does the slip table lean on an absolute place or time?  Both papers' protocols on several seeds,
and once with every knock a sample later; one JSON line per run, and their comparison.

    python -m eval.experiments.independence --out results/paper_seeds [--seeds 0-7] [--quick]

Each run is ``python -m eval.experiments.calibrate`` (the default physics; ``{"seed": N}``, and
``{"seed": FIRST, "knock_s": 0.201}`` for the shifted knock), appended to ``OUT/seeds.jsonl``.
``OUT/independence.json`` then gives, over the seeds, how many Table III rows slip (their own
trials) and how far that count varies, and, between the first seed and its shifted knock, the
largest ratio of a row's median d1^2 max over its trials.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error, make_out_dir, write_json_atomic
from eval.experiments.runner import run_configs
from eval.paper import PAPER_PROTOCOL

SHIFT_S = 1e-3  # one sample


def parse_seeds(text: str) -> list[int]:
    """``"0-7"`` or ``"0,3,5"``: the seeds, each >= 0."""
    try:
        if "-" in text:
            first, last = (int(v) for v in text.split("-"))
            seeds = list(range(first, last + 1))
        else:
            seeds = [int(v) for v in text.split(",")]
    except ValueError:
        seeds = []
    if not seeds or min(seeds) < 0:
        raise ValueError(f"--seeds must be FIRST-LAST or a comma-separated list of integers >= 0, got {text!r}")
    return seeds


def configs(seeds: list[int], quick: bool) -> list[dict]:
    extra = {"quick": True} if quick else {}
    shifted = {"seed": seeds[0], "knock_s": round(PAPER_PROTOCOL.impulse_time_s + SHIFT_S, 6), **extra}
    return [{"seed": s, **extra} for s in seeds] + [shifted]


def compare(lines: list[dict], seeds: list[int]) -> dict:
    """The comparison ``independence.json`` holds, from the runs' lines."""
    plain = {line["cfg"]["seed"]: line for line in lines if "knock_s" not in line["cfg"]}
    shifted = next(line for line in lines if "knock_s" in line["cfg"])
    rows = {s: plain[s]["slipped"] for s in seeds}
    base, moved = plain[seeds[0]]["rep_median_d1sq"], shifted["rep_median_d1sq"]
    ratios = {row: max(base[row], moved[row]) / min(base[row], moved[row]) for row in base}
    worst = max(ratios, key=ratios.get)
    return {
        "seeds": seeds,
        "table_iii_rows_that_slip_by_seed": rows,
        "table_iii_rows_that_slip_spread": max(rows.values()) - min(rows.values()),
        "knock_shift_s": SHIFT_S,
        "largest_row_median_d1sq_ratio": round(ratios[worst], 4),
        "largest_ratio_row": worst,
    }


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.independence", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for seeds.jsonl and independence.json")
    parser.add_argument("--seeds", default="0-7", help="the seeds, FIRST-LAST or a comma-separated list")
    parser.add_argument("--quick", action="store_true", help="eval.paper --quick's subset of the protocols (for tests)")
    parser.add_argument("--workers", type=int, default=2, help="runs at a time")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        return error(str(exc))
    if args.workers < 1:
        return error(f"--workers must be >= 1, got {args.workers}")
    lines_path = args.out / "seeds.jsonl"
    if lines_path.exists():
        return error(f"{lines_path} exists: give another --out, or remove it to run again")
    if not make_out_dir(args.out):
        return 2
    failed = run_configs(configs(seeds, args.quick), lines_path.resolve(), args.workers)
    if failed:
        return error(f"{failed} runs failed; {lines_path} holds the others")
    lines = [json.loads(line) for line in lines_path.read_text().splitlines()]
    result = compare(lines, seeds)
    write_json_atomic(args.out / "independence.json", result)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
