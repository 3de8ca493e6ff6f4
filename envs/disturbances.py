"""Disturbances: the striker's impulses, liquid poured into the cup, and slip ground truth.

These describe *inputs* to the simulation (forces on the cup, mass added to it).  What
the pads and the FSR make of them is left to the dynamics.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numba
import numpy as np

from envs.layout import N_ONSET_STATE, ONSET_REPORTED, ONSET_RUN_DISTANCE_M, ONSET_RUN_START_S, ONSET_THRESHOLD_M

DEFAULT_IMPULSE_DURATION_S = 0.005  # contact time of the slip paper's striker (assumed)
STRIKER_MAX_FORCE_N = 20.0  # the disturbance generator's range is 0-20 N
POUR_SPEED_M_S = 1.0  # speed of the poured stream at the rim
# Where the striker comes down on the cup's top, as the side of the grasp axis it hits (the
# thumb at -1, the fingers at +1): on the axis, or on the rim.  The papers say only that it
# hits the top of the cup; an open cup's top is its rim, and the slip protocol's default side
# is the fingers' (docs/model.md: the striker's hit).
STRIKER_HIT_SIDES = {"axis": 0.0, "rim_thumb": -1.0, "rim_fingers": 1.0}
DEFAULT_STRIKER_HIT = "rim_fingers"
# The weight paper's force analysis (its Fig. 3 and eq. 1) puts the disturbing force on the cup's
# axis: the ring it describes is the axial mode, which an off-axis hit mixes with the cup's rocking.
WEIGHT_PAPER_STRIKER_HIT = "axis"


@dataclass(frozen=True)
class Impulse:
    """One strike of the striker on the cup's rim: a half-sine force pulse, downwards."""

    time_s: float  # start of the contact
    peak_force_n: float  # peak of the half sine, 0-20 N
    duration_s: float = DEFAULT_IMPULSE_DURATION_S

    def force_n(self, t_s: float) -> float:
        u = (t_s - self.time_s) / self.duration_s
        if 0.0 <= u < 1.0:
            return self.peak_force_n * math.sin(math.pi * u)
        return 0.0

    def as_event(self) -> dict:
        return {"kind": "impulse", **asdict(self)}


def sample_midpoint_s(k: int, sample_period_s: float) -> float:
    """The time an input is read at for sample ``k``.  A sample covers [k, k+1) periods and
    holds each input at its value mid-sample, so a pulse shorter than a period is not lost
    between two sample instants."""
    return (k + 0.5) * sample_period_s


def first_sample_reached(time_s: float, sample_period_s: float) -> int:
    """The first sample an input starting at ``time_s`` reaches: the first whose middle lies
    after it (``sample_midpoint_s``)."""
    return int(math.floor(time_s * (1.0 / sample_period_s) - 0.5)) + 1


def striker_force_per_sample(impulses: list[Impulse], n_samples: int, sample_period_s: float) -> np.ndarray:
    """The striker's force on each of ``n_samples`` samples, N: the sum of the hits, each
    read mid-sample (``sample_midpoint_s``)."""
    force_n = np.zeros(n_samples)
    for imp in impulses:  # each covers a few samples: touch only those
        first = int(math.floor(imp.time_s / sample_period_s))
        last = min(n_samples, int(math.ceil((imp.time_s + imp.duration_s) / sample_period_s)) + 1)
        for k in range(max(0, first), last):
            force_n[k] += imp.force_n(sample_midpoint_s(k, sample_period_s))
    return force_n


@dataclass(frozen=True)
class Pour:
    """Liquid poured in from ``start_s`` for ``duration_s`` at ``rate_kg_s``."""

    start_s: float
    duration_s: float
    rate_kg_s: float
    speed_m_s: float = POUR_SPEED_M_S

    def rate_at(self, t_s: float) -> float:
        return self.rate_kg_s if self.start_s <= t_s < self.start_s + self.duration_s else 0.0

    def as_event(self) -> dict:
        return {"kind": "pour", **asdict(self)}


def validate_impulse(peak_force_n: float, duration_s: float, name: str = "impulse_n") -> None:
    if not (math.isfinite(peak_force_n) and 0.0 <= peak_force_n <= STRIKER_MAX_FORCE_N):
        raise ValueError(f"{name} must be in [0, {STRIKER_MAX_FORCE_N}] N (the striker's range), got {peak_force_n!r}")
    if not (math.isfinite(duration_s) and 1e-3 <= duration_s <= 0.1):
        raise ValueError(f"impulse_duration_s must be in [0.001, 0.1] s, got {duration_s!r}")




@numba.njit(cache=True, nogil=True)
def onset_update(state, slid_m, time_s):  # pragma: no cover - jitted
    """``SlipOnsetTracker.update`` on its state vector; NaN when no onset is confirmed.
    Compiled, so the environment's sample loop shares it."""
    if slid_m <= 0.0:
        state[ONSET_RUN_START_S] = math.nan
        state[ONSET_RUN_DISTANCE_M] = 0.0
        state[ONSET_REPORTED] = 0.0
        return math.nan
    if math.isnan(state[ONSET_RUN_START_S]):
        state[ONSET_RUN_START_S] = time_s
    state[ONSET_RUN_DISTANCE_M] += slid_m
    if state[ONSET_REPORTED] == 0.0 and state[ONSET_RUN_DISTANCE_M] > state[ONSET_THRESHOLD_M]:
        state[ONSET_REPORTED] = 1.0
        return state[ONSET_RUN_START_S]
    return math.nan


class SlipOnsetTracker:
    """Ground-truth slip onsets from the distance the cup slides past the pads each sample.

    A slip is a run of consecutive sliding samples whose distance adds up to more than
    ``threshold_m``; its onset is the run's first sample.  Micro-slips that stop short of
    the threshold are not slips.
    """

    def __init__(self, threshold_m: float) -> None:
        self.threshold_m = threshold_m
        self.state = np.zeros(N_ONSET_STATE)
        self.reset()

    def reset(self) -> None:
        self.state[:] = (math.nan, 0.0, 0.0, self.threshold_m)
        self.onsets_s: list[float] = []

    def update(self, slid_m: float, time_s: float) -> float | None:
        """Feed one sample (``time_s`` at the sample's start); returns an onset when one is confirmed."""
        onset = onset_update(self.state, float(slid_m), float(time_s))
        if onset == onset:  # not NaN
            self.onsets_s.append(onset)
            return onset
        return None

    @property
    def first_onset_s(self) -> float | None:
        return self.onsets_s[0] if self.onsets_s else None
