"""Least-squares straight lines with the checks both of their users need."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LineFit:
    slope: float
    intercept: float
    total_ss: float  # sum of squares of y about its mean
    regression_ss: float  # of the fitted values about the mean
    residual_ss: float  # of y about the line
    n: int

    @property
    def r_squared(self) -> float:
        return 1.0 - self.residual_ss / self.total_ss if self.total_ss > 0 else 0.0


def fit_line(x, y, x_name: str, y_name: str, caller: str) -> LineFit:
    """``y = slope*x + intercept``; errors name the caller's arguments."""
    xs = np.asarray(x, dtype=float).ravel()
    ys = np.asarray(y, dtype=float).ravel()
    if xs.shape != ys.shape:
        raise ValueError(f"{x_name} and {y_name} must have the same length, got {len(xs)} and {len(ys)}")
    if len(xs) < 3:
        raise ValueError(f"{caller} needs at least 3 samples, got {len(xs)}")
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise ValueError(f"{x_name} and {y_name} must be finite")
    if np.ptp(xs) <= 0:
        raise ValueError(f"{x_name} does not change: no line to fit")
    slope, intercept = np.polyfit(xs, ys, 1)
    fitted = slope * xs + intercept
    mean = ys.mean()
    return LineFit(
        slope=float(slope),
        intercept=float(intercept),
        total_ss=float(np.sum((ys - mean) ** 2)),
        regression_ss=float(np.sum((fitted - mean) ** 2)),
        residual_ss=float(np.sum((ys - fitted) ** 2)),
        n=len(xs),
    )
