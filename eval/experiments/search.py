"""Random search over the tapered-cup parameter space, two sets at a time.

    python -m eval.experiments.search --space wide --n 400 --seed 1 --out results/calibration_search/wide.jsonl
    python -m eval.experiments.search --space focused --n 400 --seed 2 --out results/calibration_search/focused.jsonl
    python -m eval.experiments.search --space per_material --n 400 --seed 3 \\
        --out results/calibration_search/per_material.jsonl

Each set is one ``eval.experiments.calibrate`` configuration.
"""

from __future__ import annotations

import math
import random
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error
from eval.experiments.runner import add_run_options, run_or_list

SPACES = {  # (low, high) per key; texture per material: ripple, wavelength (m)
    "wide": {
        "taper": (2.5, 6.0), "tilt": (10, 25), "kv": (5e-5, 3e-4), "vs": (5e-4, 5e-3), "damping": (0.5, 2.0),
        "ripple": (0.5, 0.95), "wavelength": (2e-5, 8e-5),
    },
    "per_material": {
        "taper_metal": (0.0, 1.5), "taper": (2.5, 6.0), "tilt": (12, 22), "kv": (5e-5, 6e-4), "vs": (5e-4, 4e-3),
        "damping": (0.7, 2.0), "ripple": (0.6, 0.95), "wavelength": (1.5e-5, 6e-5),
    },
    "focused": {
        "taper": (2.5, 6.0), "tilt": (13, 25), "kv": (1e-4, 4e-4), "vs": (5e-4, 4e-3), "damping": (0.8, 2.5),
        "ripple": (0.6, 0.95), "wavelength": (1.5e-5, 6e-5),
    },
}  # fmt: skip


def sample(rng: random.Random, space: dict) -> dict:
    """One configuration drawn from ``space`` (the draws in the order the committed searches made them)."""

    def log_uniform(low, high):
        return math.exp(rng.uniform(math.log(low), math.log(high)))

    materials = {}
    for m in ("metal", "plastic", "paper"):
        ripple = round(rng.uniform(*space["ripple"]), 3)
        materials[m] = {"friction_ripple": ripple, "texture_wavelength_m": round(log_uniform(*space["wavelength"]), 7)}
    taper = round(rng.uniform(*space["taper"]), 2)
    if "taper_metal" in space:  # a straight-ish metal tumbler, tapered disposable cups
        metal = round(rng.uniform(*space["taper_metal"]), 2)
        taper = {"metal": metal, "plastic": taper, "paper": round(rng.uniform(*space["taper"]), 2)}
    tilt = round(rng.uniform(*space["tilt"]), 1)
    kv = round(log_uniform(*space["kv"]), 6)
    vs = round(log_uniform(*space["vs"]), 5)
    damping = round(rng.uniform(*space["damping"]), 2)
    return {"taper": taper, "tilt": tilt, "kv": kv, "vs": vs, "damping": damping, "materials": materials}


def configs(space: str, n: int, seed: int) -> list[dict]:
    rng = random.Random(seed)
    return [sample(rng, SPACES[space]) for _ in range(n)]


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.search", description=__doc__.split("\n\n")[0])
    parser.add_argument("--space", choices=sorted(SPACES), default="wide", help="the parameter space")
    parser.add_argument("--n", type=int, default=400, help="how many sets")
    parser.add_argument("--seed", type=int, default=1, help="the draws' seed")
    parser.add_argument("--out", type=Path, default=None, help="the .jsonl file to append to (unless --dry-run)")
    add_run_options(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.n < 0:
        return error(f"--n must be >= 0, got {args.n}")
    if args.out is None and not args.dry_run:
        return error("--out is required (or --dry-run)")
    return run_or_list(configs(args.space, args.n, args.seed), args.out, args)


if __name__ == "__main__":
    sys.exit(main())
