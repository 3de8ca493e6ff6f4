"""What the calibration searches found, read off their .jsonl lines.

    python -m eval.experiments.summarize > results/calibration_search/summary.txt
    python -m eval.experiments.summarize wide.jsonl focused.jsonl

NAMES are files in ``--dir`` (or paths); absent, the searches' files (``FILES``).  The trade-off is
read on seed 0, as the sets were chosen; the shipped set is listed on every seed run.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error
from envs.cups import MATERIALS

DIRECTORY = Path("results/calibration_search")
FILES = [
    "wide.jsonl", "focused.jsonl", "per_material.jsonl", "taper_grid.jsonl", "paper_texture_grid.jsonl",
    "contact.jsonl",
]  # fmt: skip
SLIP_ROWS = 36  # Table III's rows
NO_SLIP_TRIALS = 27


def shipped() -> dict:
    """The shipped set's contact times and tapers, as a configuration gives them."""
    return {
        "contact_s": {m: v.striker_contact_s for m, v in MATERIALS.items()},
        "taper": {m: v.taper_deg for m, v in MATERIALS.items()},
    }


def keeps_weight_criteria(r: dict) -> bool:
    """The weight paper's criteria (paper method <= 10 %, best <= 5 %), no cup dropped, no no-slip trial slipped."""
    best = min(r["weight"]["interpolated"], r["weight"]["fit"])
    return r["weight"]["paper"] <= 10 and best <= 5 and r["dropped"] == 0 and r["ns_slipped"] == 0


def summary(every_seed: list[dict]) -> list[str]:
    """The report's lines."""
    # The trade-off is read on seed 0, as the sets were chosen.
    rows = [r for r in every_seed if r["cfg"].get("seed", 0) == 0]
    weight_ok = [r for r in rows if keeps_weight_criteria(r)]
    all_four = sum(1 for r in weight_ok if r["detected"] == SLIP_ROWS and r["ns_cross"] == 0 and r["median"] <= 6)
    lines = [
        f"{len(every_seed)} runs, {len(rows)} of them with seed 0",
        f"{len(rows)} parameter sets; {len(weight_ok)} keep the weight paper's criteria "
        "(paper method <= 10 %, best <= 5 %) and drop no cup",
        f"all four slip criteria (36/36 declared, 0 no-slip crossings, median <= 6 ms): {all_four}",
        "fewest no-slip crossings at each number of slips declared, then most growth of dF (the trade-off):",
    ]
    best = {}
    for r in weight_ok:
        rank = (r["ns_cross"], -r["dFg"], -(r["rho"]["delta_f_n"] or 0))
        if r["detected"] not in best or rank < best[r["detected"]][0]:
            best[r["detected"]] = (rank, r)
    for detected in sorted(best, reverse=True):
        r = best[detected][1]
        lines.append(
            f"  {detected:2d}/{SLIP_ROWS} declared: {r['ns_cross']} of {NO_SLIP_TRIALS} no-slip trials cross; "
            f"dF rank corr. {r['rho']['delta_f_n']}, objects with dF growing {r['dFg']}/9, d1sq growing {r['d1g']}/9; "
            f"cfg {json.dumps(r['cfg'])}"
        )
    grows = max(weight_ok, key=lambda r: (r["dFg"], r["rho"]["delta_f_n"] or 0))
    lines.append(
        f"most growth of dF: {grows['dFg']}/9 objects, rank corr. {grows['rho']['delta_f_n']} "
        f"({grows['detected']}/{SLIP_ROWS} declared, {grows['ns_cross']} no-slip crossings)"
    )
    lines.append("the shipped set on every seed run:")
    target = shipped()
    runs = [r for r in every_seed if {k: v for k, v in r["cfg"].items() if k != "seed"} == target]
    for r in sorted(runs, key=lambda r: r["cfg"].get("seed", 0)):
        best_weight = min(r["weight"]["interpolated"], r["weight"]["fit"])
        lines.append(
            f"  seed {r['cfg'].get('seed', 0)}: {r['detected']}/{SLIP_ROWS} declared ({r['slipped']} slipped), "
            f"{r['ns_cross']} no-slip crossings, weight {r['weight']['paper']:.2f} % / {best_weight:.2f} %, "
            f"dF growing {r['dFg']}/9, d1sq growing {r['d1g']}/9, "
            f"rank corr. dF {r['rho']['delta_f_n']} d1sq {r['rho']['d1sq_max']}"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.summarize", description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="the .jsonl files, in --dir or paths (default: the searches' files)")
    parser.add_argument("--dir", type=Path, default=DIRECTORY, help="where the names are")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    paths = [Path(n) if Path(n).is_file() else args.dir / n for n in (args.names or FILES)]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        return error(f"no such file: {', '.join(missing)}")
    every_seed = [json.loads(line) for p in paths for line in p.read_text().splitlines()]
    print("\n".join(summary(every_seed)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
