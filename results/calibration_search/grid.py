"""Every combination of per-material tapers (metal 0/0.5/1 deg, plastic and paper 2-6 deg), the rest as shipped.

    python results/calibration_search/grid.py --out taper_grid.jsonl
"""
import argparse
import itertools
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    configs = [{"taper": {"metal": m, "plastic": p, "paper": q}} for m, p, q in itertools.product((0.0, 0.5, 1.0), (2.0, 3.0, 4.0, 5.0, 6.0), (2.0, 3.0, 4.0, 5.0, 6.0))]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def run(cfg):
        subprocess.run([sys.executable, str(HERE / "calibrate.py"), json.dumps(cfg), str(args.out)], env=env, cwd=ROOT, capture_output=True, timeout=600)

    with ThreadPoolExecutor(2) as pool:
        list(pool.map(run, configs))


if __name__ == "__main__":
    main()
