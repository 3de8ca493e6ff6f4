"""Slip from wavelets (the slip paper): level-1 Haar DWT energy of the FSR signal.

``d1**2`` for the pair of samples ``(x[2k], x[2k+1])`` is the squared level-1 Haar detail
coefficient, ``((x[2k+1] - x[2k])/sqrt(2))**2``: the vibration energy.  A slip is declared
when it exceeds a threshold (0.01 in the paper, chosen because loading and unloading the
grip gave at most 0.002).  The grip-force decline then follows
``dF = a1*ln(d1sq_max) + a2`` (eq. 7: a1 = 0.3739, a2 = 1.9181).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pywt

from features.linefit import fit_line

SLIP_THRESHOLD_D1SQ = 0.01  # the slip paper's threshold
PAPER_A1 = 0.3739  # eq. 7
PAPER_A2 = 1.9181
_HAAR_HIGH = pywt.Wavelet("haar").dec_hi  # (-1/sqrt 2, 1/sqrt 2), in pywt's own rounding
_HAAR_H0, _HAAR_H1 = (float(c) for c in _HAAR_HIGH)
DEFAULT_RELEASE_MS = 50.0  # an event ends after d1^2 has stayed below threshold this long


def haar_d1_energy(x) -> np.ndarray:
    """Level-1 Haar detail energy of each complete pair of samples: ``pywt.dwt(x, "haar")[1]**2``.

    An odd trailing sample has no partner and is left out (pywt would pad it).
    """
    values = np.asarray(x, dtype=float).ravel()
    even = values[: len(values) // 2 * 2]
    if len(even) == 0:
        return np.zeros(0)
    return pywt.dwt(even, "haar")[1] ** 2


def slip_declarations(x, threshold: float = SLIP_THRESHOLD_D1SQ, fs_hz: float = 1000.0, release_ms: float = DEFAULT_RELEASE_MS) -> np.ndarray:
    """Sample indices at which ``SlipDetector`` fed ``x`` from its reset declares a slip:
    the batch form, equal to the streaming one (tested), vectorised over the pairs.

    A pair above ``threshold`` declares when no event is running, i.e. it is the first
    such pair or at least ``release_ms`` of quiet pairs (and at least one) lie between it
    and the previous one; the declaration falls on the pair's second sample.
    """
    release_samples = int(round(release_ms * 1e-3 * fs_hz))
    above = np.flatnonzero(haar_d1_energy(x) > threshold)
    if above.size == 0:
        return above
    quiet_pairs = np.diff(above) - 1
    starts = np.concatenate([[True], (quiet_pairs >= 1) & (2 * quiet_pairs >= release_samples)])
    return 2 * above[starts] + 1


def haar_d1_energy_per_sample(x) -> np.ndarray:
    """``SlipDetector.d1sq`` after each sample of ``x``: the latest complete pair's energy,
    held over the next pair's first sample (0 before the first pair)."""
    values = np.asarray(x, dtype=float).ravel()
    pairs = haar_d1_energy(values)
    held = np.zeros(values.size)
    held[1::2] = pairs
    held[2::2] = pairs[: held[2::2].size]
    return held


class SlipDetector:
    """Streaming Haar-energy slip detector, O(1) per sample.

    ``update(sample_n)`` returns True on the sample at which a slip is declared: the
    second sample of the first pair whose ``d1**2`` exceeds ``threshold`` since the last
    event ended.  An event ends once ``d1**2`` has stayed at or below the threshold for
    ``release_ms``; its largest ``d1**2`` is ``event_d1sq_max``.  ``d1sq`` is the latest
    pair's energy (held between pairs), identical to :func:`haar_d1_energy` on the same
    samples; ``new_pair`` says whether this sample completed a pair.

    threshold: d1^2 above which a slip is declared (N^2).
    fs_hz: sample rate (Hz).
    release_ms: quiet time that ends an event (ms).
    start_time_s: time stamp of the first sample (s).
    """

    def __init__(
        self,
        threshold: float = SLIP_THRESHOLD_D1SQ,
        fs_hz: float = 1000.0,
        release_ms: float = DEFAULT_RELEASE_MS,
        start_time_s: float = 0.0,
    ) -> None:
        if not (math.isfinite(threshold) and threshold > 0):
            raise ValueError(f"threshold must be > 0 (a d1^2 in N^2), got {threshold!r}")
        if not (math.isfinite(fs_hz) and fs_hz > 0):
            raise ValueError(f"fs_hz must be > 0, got {fs_hz!r}")
        if not (math.isfinite(release_ms) and release_ms >= 0):
            raise ValueError(f"release_ms must be >= 0 ms, got {release_ms!r}")
        self.threshold = float(threshold)
        self.fs_hz = float(fs_hz)
        self.release_samples = int(round(release_ms * 1e-3 * fs_hz))
        self.start_time_s = float(start_time_s)
        self.reset()

    def reset(self) -> None:
        self.sample_index = -1
        self.d1sq = 0.0
        self.new_pair = False
        self.in_event = False
        self.event_d1sq_max = 0.0
        self.slip_count = 0
        self.declared_positions: list[int] = []  # positions in the last block where slips were declared
        self.onset_time_s: float | None = None  # time stamp of the latest declaration
        self._first_of_pair: float | None = None
        self._quiet_samples = 0

    def update(self, sample_n: float) -> bool:
        """Feed one sample (N); True if a slip is declared on it."""
        return self.update_block((sample_n,)) > 0

    def update_block(self, samples) -> int:
        """Feed ``samples`` (N) in order, exactly as ``update`` on each; returns how many
        slips were declared among them.  Attributes describe the state after the last one.

        The loop works on local variables: per-sample attribute traffic was most of the
        detector's cost in the environment's observation wrapper.
        """
        threshold, release = self.threshold, self.release_samples
        index, first, d1sq, new_pair = self.sample_index, self._first_of_pair, self.d1sq, self.new_pair
        in_event, event_max, quiet = self.in_event, self.event_d1sq_max, self._quiet_samples
        declared, declared_at, positions = 0, None, []
        start = index
        for sample_n in samples:
            index += 1
            if first is None:
                first = float(sample_n)
                new_pair = False
                continue
            d = _HAAR_H0 * first + _HAAR_H1 * float(sample_n)
            first = None
            d1sq = d * d
            new_pair = True
            if d1sq > threshold:
                quiet = 0
                if not in_event:
                    in_event, event_max = True, d1sq
                    declared += 1
                    declared_at = index
                    positions.append(index - start - 1)
                elif d1sq > event_max:
                    event_max = d1sq
            elif in_event:
                quiet += 2
                if quiet >= release:
                    in_event = False
        self.sample_index, self._first_of_pair, self.d1sq, self.new_pair = index, first, d1sq, new_pair
        self.in_event, self.event_d1sq_max, self._quiet_samples = in_event, event_max, quiet
        self.declared_positions = positions  # where in this block slips were declared
        if declared:
            self.slip_count += declared
            self.onset_time_s = self.start_time_s + declared_at / self.fs_hz
        return declared

    @property
    def time_s(self) -> float:
        """Time stamp of the latest sample."""
        return self.start_time_s + self.sample_index / self.fs_hz

    def latency_ms(self, true_onset_s: float) -> float | None:
        """Detection latency of the latest declared slip against a known onset (ms)."""
        if self.onset_time_s is None:
            return None
        return (self.onset_time_s - true_onset_s) * 1e3


@dataclass(frozen=True)
class GripDeclineFit:
    """Least-squares fit of ``dF = a1*ln(d1sq_max) + a2`` with the slip paper's statistics."""

    a1: float
    a2: float
    n: int
    total_ss: float  # S, eq. 8
    regression_ss: float  # U
    residual_ss: float  # Q
    residual_std: float  # sigma = sqrt(Q/(n - 2)), eq. 10
    f_statistic: float  # F = U/(Q/(n - 2)), eq. 11

    def predict(self, d1sq_max) -> np.ndarray:
        return predict_grip_decline(d1sq_max, self.a1, self.a2)


def fit_grip_decline(d1sq_max, delta_f) -> GripDeclineFit:
    """Fit ``dF = a1*ln(d1sq_max) + a2`` by least squares (eq. 6) with S, U, Q, sigma and F."""
    x = np.asarray(d1sq_max, dtype=float).ravel()
    if not np.all(x > 0):
        raise ValueError("d1sq_max must be > 0 (its logarithm is fitted)")
    line = fit_line(np.log(x), delta_f, "d1sq_max", "delta_f", "fit_grip_decline")
    dof = line.n - 2
    return GripDeclineFit(
        a1=line.slope,
        a2=line.intercept,
        n=line.n,
        total_ss=line.total_ss,
        regression_ss=line.regression_ss,
        residual_ss=line.residual_ss,
        residual_std=math.sqrt(line.residual_ss / dof),
        f_statistic=line.regression_ss / (line.residual_ss / dof) if line.residual_ss > 0 else math.inf,
    )


def predict_grip_decline(d1sq_max, a1: float = PAPER_A1, a2: float = PAPER_A2):
    """Grip-force decline (N) predicted from the event's largest d1^2 (eq. 7 by default)."""
    x = np.asarray(d1sq_max, dtype=float)
    if np.any(~(x > 0)):
        raise ValueError("d1sq_max must be > 0")
    result = a1 * np.log(x) + a2
    return float(result) if result.ndim == 0 else result
