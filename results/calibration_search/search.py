"""Random search over the tapered-cup parameter space, two trials at a time.

    python results/calibration_search/search.py --space wide --n 400 --seed 1 --out results/calibration_search/wide.jsonl
    python results/calibration_search/search.py --space focused --n 400 --seed 2 --out results/calibration_search/focused.jsonl
    python results/calibration_search/search.py --space per_material --n 400 --seed 3 --out results/calibration_search/per_material.jsonl
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SPACES = {  # (low, high) per key; texture per material: ripple, wavelength (m)
    "wide": {"taper": (2.5, 6.0), "tilt": (10, 25), "kv": (5e-5, 3e-4), "vs": (5e-4, 5e-3), "damping": (0.5, 2.0), "ripple": (0.5, 0.95), "wavelength": (2e-5, 8e-5)},
    "per_material": {"taper_metal": (0.0, 1.5), "taper": (2.5, 6.0), "tilt": (12, 22), "kv": (5e-5, 6e-4), "vs": (5e-4, 4e-3), "damping": (0.7, 2.0), "ripple": (0.6, 0.95), "wavelength": (1.5e-5, 6e-5)},
    "focused": {"taper": (2.5, 6.0), "tilt": (13, 25), "kv": (1e-4, 4e-4), "vs": (5e-4, 4e-3), "damping": (0.8, 2.5), "ripple": (0.6, 0.95), "wavelength": (1.5e-5, 6e-5)},
}


def sample(rng: random.Random, space: dict) -> dict:
    def log_uniform(low, high):
        return math.exp(rng.uniform(math.log(low), math.log(high)))

    materials = {m: {"friction_ripple": round(rng.uniform(*space["ripple"]), 3), "texture_wavelength_m": round(log_uniform(*space["wavelength"]), 7)} for m in ("metal", "plastic", "paper")}
    taper = round(rng.uniform(*space["taper"]), 2)
    if "taper_metal" in space:  # a straight-ish metal tumbler, tapered disposable cups
        taper = {"metal": round(rng.uniform(*space["taper_metal"]), 2), "plastic": taper, "paper": round(rng.uniform(*space["taper"]), 2)}
    return {"taper": taper, "tilt": round(rng.uniform(*space["tilt"]), 1), "kv": round(log_uniform(*space["kv"]), 6),
            "vs": round(log_uniform(*space["vs"]), 5), "damping": round(rng.uniform(*space["damping"]), 2), "materials": materials}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--space", choices=sorted(SPACES), default="wide")
    parser.add_argument("--n", type=int, default=400)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    run_configs([sample(rng, SPACES[args.space]) for _ in range(args.n)], args.out.resolve())


def run_configs(configs: list[dict], out: Path) -> None:
    """calibrate.py on each config, two at a time, appending to ``out``."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def run(cfg):
        subprocess.run([sys.executable, str(HERE / "calibrate.py"), json.dumps(cfg), str(out)], env=env, cwd=ROOT, capture_output=True, timeout=600)

    with ThreadPoolExecutor(2) as pool:
        list(pool.map(run, configs))


if __name__ == "__main__":
    main()
