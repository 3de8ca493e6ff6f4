"""How the report writes its numbers and names things, shared by its sections."""

from __future__ import annotations


def fmt(value, digits=4) -> str:
    """A table cell: "-" for None, yes/no for a bool, a float to ``digits`` decimals."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def fmt_range(pair) -> str:
    """[low, high] to 2 decimals, or "n/a"."""
    return "n/a" if pair is None else f"{pair[0]:.2f}-{pair[1]:.2f}"


def taper_deg(trial: dict) -> float:
    """The wall taper (deg) a trial's cup had."""
    return float(trial["record"].params["cup"]["taper_deg"])
