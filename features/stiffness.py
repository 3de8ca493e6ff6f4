"""Stiffness from a squeeze test: force against displacement, as the weight paper gets k_e
from the FSR and the finger's angle sensor."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StiffnessEstimate:
    stiffness_n_per_m: float  # slope of force over displacement
    offset_n: float  # force at zero displacement
    r_squared: float  # how straight the line is
    n: int


def estimate_stiffness(force_n, displacement_m) -> StiffnessEstimate:
    """Least-squares line ``force = k*displacement + offset`` through a squeeze's samples."""
    f = np.asarray(force_n, dtype=float).ravel()
    x = np.asarray(displacement_m, dtype=float).ravel()
    if f.shape != x.shape:
        raise ValueError(f"force_n and displacement_m must have the same length, got {len(f)} and {len(x)}")
    if len(f) < 3:
        raise ValueError(f"estimate_stiffness needs at least 3 samples, got {len(f)}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(x))):
        raise ValueError("force_n and displacement_m must be finite")
    if np.ptp(x) <= 0:
        raise ValueError("displacement_m does not change: nothing was squeezed")
    k, offset = np.polyfit(x, f, 1)
    fitted = k * x + offset
    total = float(np.sum((f - f.mean()) ** 2))
    r_squared = 1.0 - float(np.sum((f - fitted) ** 2)) / total if total > 0 else 0.0
    return StiffnessEstimate(float(k), float(offset), r_squared, len(f))
