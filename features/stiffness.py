"""Stiffness from a squeeze test: force against displacement, as the weight paper gets k_e
from the FSR and the finger's angle sensor."""

from __future__ import annotations

from dataclasses import dataclass

from features.linefit import fit_line


@dataclass(frozen=True)
class StiffnessEstimate:
    stiffness_n_per_m: float  # slope of force over displacement
    offset_n: float  # force at zero displacement
    r_squared: float  # how straight the line is
    n: int


def estimate_stiffness(force_n, displacement_m) -> StiffnessEstimate:
    """Least-squares line ``force = k*displacement + offset`` through a squeeze's samples."""
    try:
        line = fit_line(displacement_m, force_n, "displacement_m", "force_n", "estimate_stiffness")
    except ValueError as exc:
        if "does not change" in str(exc):
            raise ValueError("displacement_m does not change: nothing was squeezed") from None
        raise
    return StiffnessEstimate(line.slope, line.intercept, line.r_squared, line.n)
