"""Every combination of per-material tapers (metal 0/0.5/1 deg, plastic and paper 2-6 deg), the rest as shipped.

    python results/calibration_search/grid.py --out results/calibration_search/taper_grid.jsonl
"""
import argparse
import itertools
from pathlib import Path

from search import run_configs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    tapers = itertools.product((0.0, 0.5, 1.0), (2.0, 3.0, 4.0, 5.0, 6.0), (2.0, 3.0, 4.0, 5.0, 6.0))
    run_configs([{"taper": {"metal": m, "plastic": p, "paper": q}} for m, p, q in tapers], args.out.resolve())


if __name__ == "__main__":
    main()
