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
        """Feed one sample (N); True if an impulse starts at it."""
        return bool(self.update_block((sample_n,)))

    def update_block(self, samples) -> list[int]:
        """Feed ``samples`` (N) in order, exactly as ``update`` on each;
        returns the positions within ``samples`` that ``update`` would have flagged.
        ``onset_index`` is the last onset's.  The loop works on local variables and avoids
        builtin calls: it is the feature wrapper's largest per-sample cost."""
        index, past, noise, warm, hold = self.sample_index, self._past, self._noise, self._warm, self._hold
        factor, min_jump, alpha, refractory, lag = self.jump_factor, self.min_jump_n, self._alpha, self.refractory_samples, JUMP_LAG_SAMPLES
        flagged: list[int] = []
        position = -1
        for x in map(float, samples):  # Python floats, as update() gives it: float32 or int input computes alike
            position += 1
            index += 1
            slot = index % lag
            step = x - past[slot]
            past[slot] = x
            if index < lag:
                continue
            if step < 0.0:
                step = -step
            if hold > 0:
                hold -= 1
                continue
            threshold = factor * noise
            if warm >= 8 and step > (threshold if threshold > min_jump else min_jump):
                self.onset_index = index - lag
                hold = refractory
                flagged.append(position)
                continue
            warm += 1
            noise += (step - noise) * (alpha if warm > 8 else 1.0 / warm)
        self.sample_index, self._noise, self._warm, self._hold = index, noise, warm, hold
        return flagged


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
        self.onsets_in_block: list[int] = []
        self._filled: int | None = None  # samples collected since the onset; None when idle
        self._tail = [0.0] * JUMP_LAG_SAMPLES  # the last samples fed, oldest first: a window's start

    @property
    def collecting(self) -> bool:
        return self._filled is not None

    def update(self, sample_n: float) -> MassEstimate | None:
        """Feed one sample (N); returns the latest estimate (None before the first)."""
        return self.update_block((sample_n,))

    def update_block(self, samples) -> MassEstimate | None:
        """Feed ``samples`` (N) in order, exactly as ``update`` on each; returns the
        latest estimate.  Samples are collected in slices between the impulse onsets."""
        values = list(samples)  # the onset detector converts to floats; the window buffer is float64
        flagged = self.onset.update_block(values)
        self.onsets_in_block = flagged  # positions in this block where impulses started
        # The JUMP_LAG_SAMPLES samples before this block, oldest first, then the block: a
        # window that starts at an onset begins JUMP_LAG_SAMPLES before the flagged sample.
        extended = self._tail + values
        if flagged or self._filled is not None:
            n = len(values)
            last_index = self.onset.sample_index  # the index of values[-1]
            start = 0
            for position in flagged:
                self._collect(values, start, position)
                self._buffer[:JUMP_LAG_SAMPLES] = extended[position : position + JUMP_LAG_SAMPLES]
                self._filled = JUMP_LAG_SAMPLES
                self._pending_onset = last_index - (n - 1 - position) - JUMP_LAG_SAMPLES
                start = position
            self._collect(values, start, n)
        self._tail = extended[-JUMP_LAG_SAMPLES:]
        return self.latest

    def _collect(self, values: list[float], start: int, stop: int) -> None:
        """Append ``values[start:stop]`` to the window being collected, if any; estimate
        when it is full (later values wait for the next onset)."""
        if self._filled is None or start >= stop:
            return
        size = len(self._buffer)
        take = min(stop - start, size - self._filled)
        self._buffer[self._filled : self._filled + take] = values[start : start + take]
        self._filled += take
        if self._filled == size:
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
