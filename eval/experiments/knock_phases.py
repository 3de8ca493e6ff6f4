"""One trial at a time over 8 knock times, 0-1.75 ms after 200 ms; d1^2 max and whether it slips.

    python -m eval.experiments.knock_phases MATERIAL MASS_KG GRASP_FACTOR KNOCK_N ['{CupParameters overrides}']
        [CONTACT_S[,CONTACT_S...]]

GRASP_FACTOR multiplies the cup's least holding force (eval.paper: 1.12 for the slip protocol,
2.5 for its no-slip knocks).  Each knock time k gets noise seed k.  Without CONTACT_S the hit
lasts the cup's own ``striker_contact_s``.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from envs.cli import ArgumentParser, error
from envs.cups import CupParameters
from envs.trial import simulate_trial
from features import haar_d1_energy

KNOCK_S = 0.2
OFFSETS_S = np.arange(0, 2, 0.25) * 1e-3  # 8 knock times, a quarter sample apart


def phases(
    material: str, mass_kg: float, factor: float, knock_n: float, overrides: dict, contact_s: float | None
) -> str:
    """One line: how many of the 8 knock times slip, and the spread of their d1^2 max."""
    grasp = factor * CupParameters.from_material(material, mass_kg, **overrides).holding_force_n()
    d1, slips = [], 0
    for k, offset in enumerate(OFFSETS_S):
        record = simulate_trial(
            material, mass_kg, grasp, knock_n, duration_s=0.5, seed=k, impulse_time_s=KNOCK_S + offset,
            impulse_duration_s=contact_s, cup_overrides=overrides,
        )  # fmt: skip
        d1.append(haar_d1_energy(record.fsr_n).max())
        slips += record.slip_onset_s is not None
    return (
        f"{material} {mass_kg} kg, {factor} x holding, {knock_n:g} N, {json.dumps(overrides)}, contact {contact_s} s: "
        f"slips {slips}/{len(OFFSETS_S)}, d1^2 max min {min(d1):.4f} median {np.median(d1):.4f} max {max(d1):.4f}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m eval.experiments.knock_phases", description=__doc__.split("\n\n")[0])
    parser.add_argument("material")
    parser.add_argument("mass_kg", type=float)
    parser.add_argument("grasp_factor", type=float, help="the grasp over the cup's least holding force")
    parser.add_argument("knock_n", type=float, help="the striker's peak force (N)")
    parser.add_argument("overrides", nargs="?", default="{}", help="CupParameters fields to change, a JSON object")
    parser.add_argument("contacts", nargs="?", default=None, help="the striker's contact times (s), comma-separated")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        overrides = json.loads(args.overrides)
        contacts = [float(c) for c in args.contacts.split(",")] if args.contacts else [None]
        CupParameters.from_material(args.material, args.mass_kg, **overrides)
    except (ValueError, TypeError) as exc:
        return error(str(exc))
    for contact in contacts:
        print(phases(args.material, args.mass_kg, args.grasp_factor, args.knock_n, overrides, contact), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
