"""Exhaustive grids, the rest of the physics as shipped.

    python results/calibration_search/grid.py --grid taper --out results/calibration_search/taper_grid.jsonl
    python results/calibration_search/grid.py --grid paper_texture --out results/calibration_search/paper_texture_grid.jsonl

taper: every per-material taper with metal 0/0.5/1 deg and plastic and paper 2-6 deg.
paper_texture: the paper cup's texture (wavelength 15-30 um, ripple 0.8-0.95) on the tapers shipped then.
"""
import argparse
import itertools
from pathlib import Path

from search import run_configs

PREVIOUS_TAPERS = {"metal": 0.0, "plastic": 6.0, "paper": 4.0}  # the tapers shipped when these grids ran
GRIDS = {
    "taper": [{"taper": {"metal": m, "plastic": p, "paper": q}} for m, p, q in itertools.product((0.0, 0.5, 1.0), (2.0, 3.0, 4.0, 5.0, 6.0), (2.0, 3.0, 4.0, 5.0, 6.0))],
    "paper_texture": [
        {"taper": PREVIOUS_TAPERS, "materials": {"paper": {"texture_wavelength_m": w, "friction_ripple": r}}}
        for w, r in itertools.product((1.5e-5, 2e-5, 2.5e-5, 3e-5), (0.8, 0.9, 0.95))
    ],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", choices=sorted(GRIDS), required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    run_configs(GRIDS[args.grid], args.out.resolve())


if __name__ == "__main__":
    main()
