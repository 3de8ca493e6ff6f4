"""One trial at a time over 8 knock times, 0-1.75 ms after 200 ms; d1^2 max and whether it slips.

    python results/calibration_search/knock_phases.py MATERIAL MASS_KG GRASP_FACTOR KNOCK_N '{CupParameters overrides}' CONTACT_S[,CONTACT_S...]

GRASP_FACTOR multiplies the cup's least holding force (eval.paper: 1.12 for the slip
protocol, 2.5 for its no-slip knocks).  Each knock time k gets noise seed k.  A research
script for issue 4, not part of the package.
"""
import json
import sys

import numpy as np

from envs.hand_model import CupParameters
from envs.trial import simulate_trial
from features import haar_d1_energy

material, mass, factor, knock_n = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
overrides = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
contacts = [float(c) for c in sys.argv[6].split(",")] if len(sys.argv) > 6 else [None]
grasp = factor * CupParameters.from_material(material, mass, **overrides).holding_force_n()
offsets_s = np.arange(0, 2, 0.25) * 1e-3
for contact in contacts:
    d1, slips = [], 0
    for k, offset in enumerate(offsets_s):
        record = simulate_trial(material, mass, grasp, knock_n, duration_s=0.5, seed=k, impulse_time_s=0.2 + offset, impulse_duration_s=contact, cup_overrides=overrides)
        d1.append(haar_d1_energy(record.fsr_n).max())
        slips += record.slip_onset_s is not None
    print(f"{material} {mass} kg, {factor} x holding, {knock_n:g} N, {json.dumps(overrides)}, contact {contact} s: "
          f"slips {slips}/{len(offsets_s)}, d1^2 max min {min(d1):.4f} median {np.median(d1):.4f} max {max(d1):.4f}")
