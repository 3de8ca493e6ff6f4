"""How the report writes its numbers and names things, shared by its sections."""

from __future__ import annotations

from envs.cups import MATERIALS
from eval.paper.protocol import PLACEMENT_DRAWN, SLIP_OBJECTS
from features import frequency_from_mass


def fmt(value, digits=4) -> str:
    """A table cell: "-" for None, yes/no for a bool, a float to ``digits`` decimals."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def fmt_phase_range(pair) -> str:
    """[low, high] of texture phases, to 2 decimals (one number where they round alike)."""
    low, high = pair
    return f"{low:.2f}" if round(low, 2) == round(high, 2) else f"{low:.2f}-{high:.2f}"


def fmt_range(pair) -> str:
    """[low, high] to 2 decimals, or "n/a"."""
    return "n/a" if pair is None else f"{pair[0]:.2f}-{pair[1]:.2f}"


def describe_placement(label: str) -> str:
    """A placement's ``placement_label``, in words."""
    if label == PLACEMENT_DRAWN:
        return "a placement drawn from each trial's seed"
    if label == "0":
        return "phase 0, where the friction is its mean and a slide first runs into a dip"
    return f"phase {label} of the texture's wavelength"


def ring_hz_range(material: str) -> str:
    """The range of the slip paper's cups of one material's ringing frequencies (Hz)."""
    k_e = MATERIALS[material].stiffness_n_per_m
    hz = [frequency_from_mass(mass, k_e) for m, mass in SLIP_OBJECTS if m == material]
    return f"{min(hz):.0f}-{max(hz):.0f}"


def taper_deg(trial: dict) -> float:
    """The wall taper (deg) a trial's cup had."""
    return float(trial["record"].params["cup"]["taper_deg"])
