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


def stiffness_from_settled_grasp(grasp_force_n: float, thumb_travel_mm: float, axial_to_equivalent, fallback_n_per_m: float) -> float:
    """k_e from a settled grasp, as the weight paper's squeeze: the grasp force along the
    thumb's axis (the motor's force) over the thumb's travel
    (measured from where the pads meet the object) is the pads' axial stiffness, which
    ``axial_to_equivalent`` (the hand's pad geometry) turns into k_e.  ``fallback_n_per_m``
    when there is no converter or too little force or travel to divide."""
    force_n = float(grasp_force_n)
    travel_m = float(thumb_travel_mm) * 1e-3
    if axial_to_equivalent is None or not (force_n > 0.05 and travel_m > 1e-7):
        return fallback_n_per_m
    return float(axial_to_equivalent(force_n / travel_m))


def estimate_stiffness(force_n, displacement_m) -> StiffnessEstimate:
    """Least-squares line ``force = k*displacement + offset`` through a squeeze's samples."""
    try:
        line = fit_line(displacement_m, force_n, "displacement_m", "force_n", "estimate_stiffness")
    except ValueError as exc:
        if "does not change" in str(exc):
            raise ValueError("displacement_m does not change: nothing was squeezed") from None
        raise
    return StiffnessEstimate(line.slope, line.intercept, line.r_squared, line.n)
