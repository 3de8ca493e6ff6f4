"""Impulses in a continuous stream, and a mass estimate that updates after each one.

``ImpulseOnsetDetector`` flags the sample at which the force jumps by much more than the
stream's own sample-to-sample noise; ``StreamingMassEstimator`` then collects the samples
from that onset on and runs :func:`features.estimate_mass` on them, exactly as the batch
call on the same samples would, and holds the estimate until the next impulse.  Both are
O(1) per sample but for the one estimate per impulse.
"""

from __future__ import annotations

import math

import numpy as np

from features.weight import DEFAULT_SKIP_SAMPLES, PAPER_WINDOW_SAMPLES, MassEstimate, estimate_mass

JUMP_LAG_SAMPLES = 4  # a jump is the change over this many samples (an impulse rises over a few ms)
DEFAULT_JUMP_FACTOR = 6.0  # a jump of this many mean absolute lagged differences is an impulse
DEFAULT_MIN_JUMP_N = 0.02  # and at least this big (N), so a quiet sensor does not trigger on noise
NOISE_TIME_CONSTANT_MS = 100.0  # memory of the noise level
DEFAULT_REFRACTORY_MS = 300.0  # one impulse, one onset: the ring lasts about 300 ms


class ImpulseOnsetDetector:
    """Flags impulses: ``update(sample)`` is True on the first sample of a jump.

    A jump is a change over ``JUMP_LAG_SAMPLES`` samples larger than ``jump_factor`` times
    the running mean absolute change over the same lag, and than ``min_jump_n``.  The
    noise level is learnt only outside impulses; after an onset, ``refractory_ms`` pass
    before the next can be flagged.  ``onset_index`` is the index of the sample the
    change is measured from (the last quiet one).
    """

    def __init__(
        self,
        fs_hz: float = 1000.0,
        jump_factor: float = DEFAULT_JUMP_FACTOR,
        min_jump_n: float = DEFAULT_MIN_JUMP_N,
        refractory_ms: float = DEFAULT_REFRACTORY_MS,
    ) -> None:
        if not (math.isfinite(fs_hz) and fs_hz > 0):
            raise ValueError(f"fs_hz must be > 0, got {fs_hz!r}")
        if not jump_factor > 0 or not min_jump_n >= 0 or not refractory_ms >= 0:
            raise ValueError("jump_factor must be > 0, min_jump_n and refractory_ms >= 0")
        self.fs_hz = float(fs_hz)
        self.jump_factor = float(jump_factor)
        self.min_jump_n = float(min_jump_n)
        self.refractory_samples = int(round(refractory_ms * 1e-3 * fs_hz))
        self._alpha = 1.0 - math.exp(-1.0 / (NOISE_TIME_CONSTANT_MS * 1e-3 * fs_hz))
        self.reset()

    def reset(self) -> None:
        self.sample_index = -1
        self.onset_index: int | None = None
        self._past = [0.0] * JUMP_LAG_SAMPLES  # ring of the last samples (a list: per-sample Python is cheapest on lists)
        self._noise = 0.0
        self._warm = 0
        self._hold = 0

    def update(self, sample_n: float) -> bool:
        self.sample_index += 1
        x = float(sample_n)
        slot = self.sample_index % JUMP_LAG_SAMPLES
        lagged = self._past[slot]
        self._past[slot] = x
        if self.sample_index < JUMP_LAG_SAMPLES:
            return False
        step = abs(x - lagged)
        if self._hold > 0:
            self._hold -= 1
            return False
        threshold = self.jump_factor * self._noise
        if self._warm >= 8 and step > (threshold if threshold > self.min_jump_n else self.min_jump_n):
            self.onset_index = self.sample_index - JUMP_LAG_SAMPLES
            self._hold = self.refractory_samples
            return True
        self._warm += 1
        self._noise += (step - self._noise) * (self._alpha if self._warm > 8 else 1.0 / self._warm)
        return False


class StreamingMassEstimator:
    """Mass estimate updated after each impulse and held in between.

    fs_hz: sample rate (Hz).
    stiffness_n_per_m: the object's equivalent stiffness k_e (N/m).
    method: one of ``features.MASS_METHODS``.
    skip_samples, window_samples: as :func:`features.estimate_mass`, counted from the onset.
    onset: the impulse detector; a default ``ImpulseOnsetDetector`` if None.
    """

    def __init__(
        self,
        fs_hz: float,
        stiffness_n_per_m: float,
        method: str = "interpolated",
        skip_samples: int = DEFAULT_SKIP_SAMPLES,
        window_samples: int = PAPER_WINDOW_SAMPLES,
        onset: ImpulseOnsetDetector | None = None,
    ) -> None:
        # Validate once, up front, with the batch function's own checks.
        estimate_mass(np.sin(np.arange(skip_samples + window_samples)), fs_hz, stiffness_n_per_m, method=method, skip_samples=skip_samples, window_samples=window_samples)
        self.fs_hz = fs_hz
        self.stiffness_n_per_m = stiffness_n_per_m
        self.method = method
        self.skip_samples = skip_samples
        self.window_samples = window_samples
        self.onset = onset or ImpulseOnsetDetector(fs_hz)
        self._buffer = np.zeros(skip_samples + window_samples)
        self.reset()

    def reset(self) -> None:
        self.onset.reset()
        self.latest: MassEstimate | None = None
        self.latest_onset_index: int | None = None
        self.n_estimates = 0
        self._filled: int | None = None  # samples collected since the onset; None when idle
        self._recent = [0.0] * JUMP_LAG_SAMPLES  # the samples the onset detector looks back over
        self._count = 0

    @property
    def collecting(self) -> bool:
        return self._filled is not None

    def update(self, sample_n: float) -> MassEstimate | None:
        x = float(sample_n)
        if self.onset.update(x):
            # The onset lies JUMP_LAG_SAMPLES back: the window starts there.
            for j in range(JUMP_LAG_SAMPLES):
                self._buffer[j] = self._recent[(self._count + j) % JUMP_LAG_SAMPLES]
            self._filled = JUMP_LAG_SAMPLES
            self._pending_onset = self.onset.onset_index
        self._recent[self._count % JUMP_LAG_SAMPLES] = x
        self._count += 1
        if self._filled is not None:
            self._buffer[self._filled] = x
            self._filled += 1
            if self._filled == len(self._buffer):
                self.latest = estimate_mass(
                    self._buffer,
                    self.fs_hz,
                    self.stiffness_n_per_m,
                    method=self.method,
                    skip_samples=self.skip_samples,
                    window_samples=self.window_samples,
                )
                self.latest_onset_index = self._pending_onset
                self.n_estimates += 1
                self._filled = None
        return self.latest
