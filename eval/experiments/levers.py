"""One lever at a time on the shipped set, with every trial's knock time drawn: does any separate
the slips from the trials that hold, and what does the pads' placement on the wall's texture do?

    python -m eval.experiments.levers results/calibration_search/levers.jsonl   # runs the sets not yet in it
    S=results/calibration_search; python -m eval.experiments.levers --table $S/levers.jsonl > $S/levers.txt

Each set is one ``eval.experiments.calibrate`` run (both papers' protocols of eval.paper, seed 0, with
each Table III row and each no-slip trial run 9 times).  The last column counts the Table III rows
that slip with each row's trial rerun at eval.paper's placements 0, 0.25, 0.5, 0.75 and drawn (a set's
texture_phase places every other trial).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from envs.cli import ArgumentParser, error
from eval.experiments.runner import add_run_options, run_or_list

SHIPPED = {
    "knock_jitter_s": 0.002,
    "contact_s": {"metal": 0.00275, "plastic": 0.0055, "paper": 0.0075},
    "taper": {"metal": 0.75, "plastic": 6.0, "paper": 4.0},
}


def all_ripple(ripple: float) -> dict:
    """Every material's texture swing set to ``ripple``."""
    return {m: {"friction_ripple": ripple} for m in ("metal", "plastic", "paper")}


LEVERS = {  # name -> the keys changed from SHIPPED
    "shipped": {},
    "FSR tilt 10 deg": {"tilt": 10.0},
    "FSR tilt 25 deg": {"tilt": 25.0},
    "silicone damping x3 (kv 0.3 ms)": {"kv": 3e-4},
    "silicone damping x6 (kv 0.6 ms)": {"kv": 6e-4},
    "Stribeck velocity 0.2 mm/s": {"vs": 2e-4},
    "paper mu_k 1.2 (mu_s 1.6)": {"materials": {"paper": {"kinetic_friction": 1.2}}},
    "metal hit 8 ms, paper hit 11 ms": {"contact_s": {"metal": 0.008, "plastic": 0.0055, "paper": 0.011}},
    "paper texture 0.4 mm": {"materials": {"paper": {"texture_wavelength_m": 4e-4}}},
    "paper texture 0.8 mm": {"materials": {"paper": {"texture_wavelength_m": 8e-4}}},
    "placement drawn per trial": {"texture_phase": "drawn"},
    "placement drawn, ripple 0.4": {"texture_phase": "drawn", "materials": all_ripple(0.4)},
    "placement drawn, ripple 0.2": {"texture_phase": "drawn", "materials": all_ripple(0.2)},
}
PLACED_AT = ("0", "0.25", "0.5", "0.75", "drawn")


def cfg_of(name: str) -> dict:
    """The configuration of the lever ``name``: the shipped set with its keys changed, and its name."""
    return {**SHIPPED, **LEVERS[name], "lever": name}


def table(path: Path) -> str:
    """The levers' lines of ``path`` as a table (``levers.txt``), in ``LEVERS``'s order."""
    rows = {}
    for line in path.read_text().splitlines():
        r = json.loads(line)
        rows[r["cfg"]["lever"]] = r
    out = [
        f"{'lever':34s} {'weight % (paper/fit)':>20s} {'III declared':>12s} {'x9 declared':>12s} {'holds > 0.01':>12s} "
        f"{'lowest slip':>11s} {'highest hold':>12s} {'best thr errors':>15s} {'dF/d1 grow x9':>13s} "
        f"{'III slip placed at 0/.25/.5/.75/drawn':>39s}"
    ]
    for name in LEVERS:
        if name in rows:
            out.append(_row(name, rows[name]))
    return "\n".join(out)


def _row(name: str, r: dict) -> str:
    sep, placed = r["separability"], r["placements"]
    return (
        f"{name:34s} {r['weight']['paper']:9.1f} /{r['weight']['fit']:5.2f} {r['detected']:>5d} of {r['slipped']:<3d} "
        f"{r['rep_detected']:>5d} of {r['rep_slipped']:<3d} {sep['holds_above_threshold']:>5d} of {sep['holds']:<3d} "
        f"{sep['lowest_slip_d1sq_max']:11.4f} {sep['highest_hold_d1sq_max']:12.4f} "
        f"{sep['best_threshold_errors']:>8d} of {sep['slips'] + sep['holds']:<3d} "
        f"{r['rep_dFg']:>6d} / {r['rep_d1g']:<4d} {' / '.join(str(placed[k]) for k in PLACED_AT):>39s}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.levers", description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, nargs="?", default=None, help="the .jsonl file to run the missing sets into")
    parser.add_argument("--table", type=Path, default=None, help="print a .jsonl file's levers as a table instead")
    add_run_options(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if (args.out is None) == (args.table is None):
        return error("give either OUT (to run the sets) or --table FILE (to print them)")
    if args.table is not None:
        if not args.table.is_file():
            return error(f"--table {args.table}: no such file")
        print(table(args.table))
        return 0
    done = set()
    if args.out.exists():
        done = {json.loads(line)["cfg"].get("lever") for line in args.out.read_text().splitlines()}
    return run_or_list([cfg_of(name) for name in LEVERS if name not in done], args.out, args)


if __name__ == "__main__":
    sys.exit(main())
