"""One lever at a time on the shipped set, with every trial's knock time drawn: does any separate
the slips from the trials that hold, and what does the pads' placement on the wall's texture do?

    python results/calibration_search/levers.py results/calibration_search/levers.jsonl   # runs the sets not yet in it
    python results/calibration_search/levers.py --table results/calibration_search/levers.jsonl > results/calibration_search/levers.txt

Each set is one calibrate.py run (both papers' protocols of eval.paper, seed 0, with each Table III
row and each no-slip trial run 9 times).  The last column counts the Table III rows that slip with each
row's trial rerun at eval.paper's placements 0, 0.25, 0.5, 0.75 and drawn (a set's texture_phase places
every other trial).  A research script for issue 4, not part of the package.
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from search import run_configs  # noqa: E402

SHIPPED = {
    "knock_jitter_s": 0.002,
    "contact_s": {"metal": 0.00275, "plastic": 0.0055, "paper": 0.0075},
    "taper": {"metal": 0.75, "plastic": 6.0, "paper": 4.0},
}
ALL_RIPPLE = lambda r: {m: {"friction_ripple": r} for m in ("metal", "plastic", "paper")}  # noqa: E731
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
    "placement drawn, ripple 0.4": {"texture_phase": "drawn", "materials": ALL_RIPPLE(0.4)},
    "placement drawn, ripple 0.2": {"texture_phase": "drawn", "materials": ALL_RIPPLE(0.2)},
}


def cfg_of(name: str) -> dict:
    return {**SHIPPED, **LEVERS[name], "lever": name}


def table(path: Path) -> str:
    rows = {}
    for line in path.read_text().splitlines():
        r = json.loads(line)
        rows[r["cfg"]["lever"]] = r
    head = (
        f"{'lever':34s} {'weight % (paper/fit)':>20s} {'III declared':>12s} {'x9 declared':>12s} {'holds > 0.01':>12s} "
        f"{'lowest slip':>11s} {'highest hold':>12s} {'best thr errors':>15s} {'dF/d1 grow x9':>13s} {'III slip placed at 0/.25/.5/.75/drawn':>39s}"
    )
    out = [head]
    for name in LEVERS:
        if name not in rows:
            continue
        r = rows[name]
        sep, placed = r["separability"], r["placements"]
        out.append(
            f"{name:34s} {r['weight']['paper']:9.1f} /{r['weight']['fit']:5.2f} {r['detected']:>5d} of {r['slipped']:<3d} "
            f"{r['rep_detected']:>5d} of {r['rep_slipped']:<3d} {sep['holds_above_threshold']:>5d} of {sep['holds']:<3d} "
            f"{sep['lowest_slip_d1sq_max']:11.4f} {sep['highest_hold_d1sq_max']:12.4f} {sep['best_threshold_errors']:>8d} of {sep['slips'] + sep['holds']:<3d} "
            f"{r['rep_dFg']:>6d} / {r['rep_d1g']:<4d} {' / '.join(str(placed[k]) for k in ('0', '0.25', '0.5', '0.75', 'drawn')):>39s}"
        )
    return "\n".join(out)


if __name__ == "__main__":
    if sys.argv[1] == "--table":
        print(table(Path(sys.argv[2])))
    else:
        out = Path(sys.argv[1])
        done = {json.loads(line)["cfg"]["lever"] for line in out.read_text().splitlines()} if out.exists() else set()
        run_configs([cfg_of(name) for name in LEVERS if name not in done], out)
