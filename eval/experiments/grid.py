"""Exhaustive grids, the rest of the physics as shipped, two sets at a time.

    python -m eval.experiments.grid --grid taper --out results/calibration_search/taper_grid.jsonl
    python -m eval.experiments.grid --grid paper_texture --out results/calibration_search/paper_texture_grid.jsonl

taper: every per-material taper with metal 0/0.5/1 deg and plastic and paper 2-6 deg.
paper_texture: the paper cup's texture (wavelength 15-30 um, ripple 0.8-0.95) on the tapers shipped then.
Each set is one ``eval.experiments.calibrate`` configuration.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error
from eval.experiments.runner import add_run_options, run_or_list

PREVIOUS_TAPERS = {"metal": 0.0, "plastic": 6.0, "paper": 4.0}  # the tapers shipped when these grids ran
TAPERS_DEG = {"metal": (0.0, 0.5, 1.0), "plastic": (2.0, 3.0, 4.0, 5.0, 6.0), "paper": (2.0, 3.0, 4.0, 5.0, 6.0)}
PAPER_TEXTURES = {"texture_wavelength_m": (1.5e-5, 2e-5, 2.5e-5, 3e-5), "friction_ripple": (0.8, 0.9, 0.95)}
GRIDS = {
    "taper": [
        {"taper": {"metal": m, "plastic": p, "paper": q}} for m, p, q in itertools.product(*TAPERS_DEG.values())
    ],
    "paper_texture": [
        {"taper": PREVIOUS_TAPERS, "materials": {"paper": {"texture_wavelength_m": w, "friction_ripple": r}}}
        for w, r in itertools.product(*PAPER_TEXTURES.values())
    ],
}


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.grid", description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", choices=sorted(GRIDS), required=True, help="which grid")
    parser.add_argument("--out", type=Path, default=None, help="the .jsonl file to append to (unless --dry-run)")
    add_run_options(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.out is None and not args.dry_run:
        return error("--out is required (or --dry-run)")
    return run_or_list(GRIDS[args.grid], args.out, args)


if __name__ == "__main__":
    sys.exit(main())
