"""Where the thumb's pad comes to rest on the wall's texture after the hand-over, for each placement
(a fraction of the texture's wavelength, 0-0.95 in steps of 0.05), on the slip paper's nine cups at
eval.paper's slip grasp (SLIP_GRASP_FACTOR x the holding force), noise off, no knock.

    python results/placement_check/rest_phases.py > results/placement_check/rest_phases.txt

A research script for issue 4, not part of the package.
"""
import numpy as np

from envs import simulate_trial
from envs.hand_model import CupParameters
from eval.paper import SLIP_GRASP_FACTOR, SLIP_OBJECTS

PLACEMENTS = np.round(np.arange(0.0, 1.0, 0.05), 2)
print("placed  " + " ".join(f"{p:5.2f}" for p in PLACEMENTS))
for material, mass in SLIP_OBJECTS:
    grasp = SLIP_GRASP_FACTOR * CupParameters.from_material(material, mass).holding_force_n()
    rest = [simulate_trial(material, mass, grasp, 0.0, duration_s=0.02, noise=False, texture_phase=float(p)).params["texture_phase_at_rest"] for p in PLACEMENTS]
    print(f"{material[:3]} {mass:.3f} " + " ".join(f"{r:5.2f}" for r in rest))
