"""The load the grip must hold, read off the thumb's tilted FSR: the wall's friction on the pad.

The FSR lies on the thumb's pulp with its axis tilted up from the grasp axis by beta, so it
reads ``R = H cos(beta) + f sin(beta)`` of the thumb's squeeze ``H`` and the friction ``f``
the wall puts on the pad (:mod:`envs.hand_model`).  The motor's force ``M`` on the thumb
stands in for the squeeze, which it balances while the thumb is still, so

    f_hat = (R - M cos(beta)) / sin(beta)      (N)

While the cup sticks, ``f`` is the thumb's share of the cup's weight and of a pour's push, so
``f_hat`` rises as the cup fills, which neither the weight estimate (it needs a knock) nor the
slip detector (it needs a slide) sees.  A knock rings through ``R`` for tens of milliseconds,
so ``f_hat`` is smoothed by an exponential moving average of time constant ``tau_s``, one
update per block of samples (a policy period):

    L_k = L_{k-1} + (1 - exp(-n_k / (tau_s fs_hz))) (f_hat_k - L_{k-1})

with ``f_hat_k`` from the block's mean reading and the motor force at its end, and ``L_0`` the
settled grasp's ``f_hat``.  ``LoadTracker`` holds ``L`` and its change since the grasp,
``L - L_0``; :func:`load_trace` is the same over a whole recording.
"""

from __future__ import annotations

import math

import numpy as np

from features.events import check_positive

# The hand model's tilt (envs.hand_model.FSR_TILT_DEG, which a test checks); features/ does
# not import the simulator.
DEFAULT_FSR_TILT_DEG = 15.0
DEFAULT_TAU_S = 0.1  # about ten policy periods: longer than a knock's ringing, shorter than a pour


def _check(fs_hz: float, tau_s: float, fsr_tilt_deg: float) -> None:
    check_positive(fs_hz=fs_hz, tau_s=tau_s)
    if not (isinstance(fsr_tilt_deg, (int, float)) and 0 < fsr_tilt_deg <= 45):
        raise ValueError(f"fsr_tilt_deg must be in (0, 45] deg (a flat sensor reads no friction), got {fsr_tilt_deg!r}")


def wall_friction_n(reading_n, motor_force_n, fsr_tilt_deg: float = DEFAULT_FSR_TILT_DEG):
    """``f_hat``: the wall's friction on the thumb pad from the FSR reading and the motor force (N)."""
    beta = math.radians(fsr_tilt_deg)
    return (np.asarray(reading_n, dtype=float) - np.asarray(motor_force_n, dtype=float) * math.cos(beta)) / math.sin(beta)


class LoadTracker:
    """Streaming smoothed wall friction and its change since the grasp (module docstring).

    fs_hz: sample rate (Hz).
    tau_s: time constant of the smoothing (s).
    fsr_tilt_deg: the FSR's tilt up from the grasp axis (deg).
    """

    def __init__(self, fs_hz: float = 1000.0, tau_s: float = DEFAULT_TAU_S, fsr_tilt_deg: float = DEFAULT_FSR_TILT_DEG) -> None:
        _check(fs_hz, tau_s, fsr_tilt_deg)
        self.fs_hz, self.tau_s, self.fsr_tilt_deg = float(fs_hz), float(tau_s), float(fsr_tilt_deg)
        # Scalar arithmetic, not numpy's: the update runs every policy step (1 us, not 13).
        beta = math.radians(self.fsr_tilt_deg)
        self._cos, self._sin = math.cos(beta), math.sin(beta)
        self._gains: dict[int, float] = {}  # smoothing gain per block length
        self.reset()

    def reset(self) -> None:
        self.load_n = 0.0
        self.start_n: float | None = None  # the settled grasp's f_hat (None before the first block)

    @property
    def change_n(self) -> float:
        """Smoothed wall friction minus the settled grasp's (N); 0 before the first block."""
        return 0.0 if self.start_n is None else self.load_n - self.start_n

    def update_block(self, readings_n, motor_force_n: float) -> float:
        """Take one block of FSR readings (N) and the motor force at its end (N); return ``L``.
        The first block after ``reset`` is the settled grasp: it sets ``L_0`` and ``L``."""
        n = len(readings_n)
        if n == 0:
            raise ValueError("update_block needs at least one FSR reading")
        f_hat = (math.fsum(readings_n) / n - motor_force_n * self._cos) / self._sin
        if self.start_n is None:
            self.start_n = self.load_n = f_hat
        else:
            gain = self._gains.get(n)
            if gain is None:
                gain = self._gains[n] = 1.0 - math.exp(-n / (self.tau_s * self.fs_hz))
            self.load_n += gain * (f_hat - self.load_n)
        return self.load_n


def load_trace(block_readings, motor_force_n, fs_hz: float = 1000.0, tau_s: float = DEFAULT_TAU_S, fsr_tilt_deg: float = DEFAULT_FSR_TILT_DEG) -> tuple[np.ndarray, np.ndarray]:
    """``L`` and ``L - L_0`` after each block of a recording: what ``LoadTracker`` holds.

    block_readings: a sequence of blocks of FSR readings (N), the first the settled grasp;
    motor_force_n: the motor force at the end of each block (N)."""
    _check(fs_hz, tau_s, fsr_tilt_deg)
    if len(block_readings) != len(motor_force_n):
        raise ValueError(f"block_readings and motor_force_n differ in length: {len(block_readings)} and {len(motor_force_n)}")
    if any(len(b) == 0 for b in block_readings):
        raise ValueError("every block needs at least one FSR reading")
    f_hat = wall_friction_n([np.mean(b) for b in block_readings], motor_force_n, fsr_tilt_deg)
    gains = 1.0 - np.exp(-np.array([len(b) for b in block_readings], dtype=float) / (tau_s * fs_hz))
    load = np.empty(len(f_hat))
    for k, value in enumerate(f_hat):
        load[k] = value if k == 0 else load[k - 1] + gains[k] * (value - load[k - 1])
    return load, load - load[0] if len(load) else load
