"""A memory of recent disturbances: how often the cup was knocked or slipped lately, and how
long ago the last one was.

A policy that sees only the last 32 ms of the FSR cannot tell a cup that is knocked three times
a second from one knocked once, nor a wall that keeps slipping from one that slipped once.
``EventMemory`` keeps, for one kind of event (an impulse onset flagged by
:class:`features.ImpulseOnsetDetector`, a slip declared by :class:`features.SlipDetector`):

* a trace: every event adds 1 and the trace decays as exp(-t/tau), so a steady rate of r
  events per second holds it near r * tau;
* the time since the last event (s), capped at ``cap_s`` (also before the first event).

``update_block`` takes a block of samples as the number of samples and the positions of the
events in it, and equals :func:`event_memory` (the batch form over a whole recording) at the
block's last sample.
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_TAU_S = 1.0  # the trace's memory: about three knocks of a 3 Hz striker
DEFAULT_CAP_S = 1.0  # "long ago": beyond this the time since the last event is not told apart


def check_positive(**values: float) -> None:
    """A one-line ValueError naming the first of ``values`` that is not a finite number > 0."""
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a number > 0, got {value!r}")


class EventMemory:
    """Streaming trace and time since the last event (see the module docstring).

    fs_hz: sample rate (Hz).
    tau_s: time constant of the trace's decay (s).
    cap_s: the time since the last event is at most this (s).
    """

    def __init__(self, fs_hz: float = 1000.0, tau_s: float = DEFAULT_TAU_S, cap_s: float = DEFAULT_CAP_S) -> None:
        check_positive(fs_hz=fs_hz, tau_s=tau_s, cap_s=cap_s)
        self.fs_hz, self.tau_s, self.cap_s = float(fs_hz), float(tau_s), float(cap_s)
        self._decay = math.exp(-1.0 / (tau_s * fs_hz))  # per sample
        self.reset()

    def reset(self) -> None:
        self.trace = 0.0
        self._since_samples: int | None = None  # samples since the last event (None: none yet)

    @property
    def since_s(self) -> float:
        """Time from the last event to the latest sample (s), at most ``cap_s``."""
        if self._since_samples is None:
            return self.cap_s
        return min(self._since_samples / self.fs_hz, self.cap_s)

    def update_block(self, n_samples: int, positions=()) -> None:
        """Advance by ``n_samples`` samples with events at ``positions`` (0-based within the block)."""
        n = int(n_samples)
        trace = self.trace * self._decay**n
        last = None
        for p in positions:
            if not 0 <= p < n:
                raise ValueError(f"event position {p} is outside the block of {n} samples")
            trace += self._decay ** (n - 1 - p)
            last = p if last is None else max(last, p)
        self.trace = trace
        if last is not None:
            self._since_samples = n - 1 - last
        elif self._since_samples is not None:
            self._since_samples += n


def event_memory(event_indices, n_samples: int, fs_hz: float = 1000.0, tau_s: float = DEFAULT_TAU_S, cap_s: float = DEFAULT_CAP_S) -> tuple[np.ndarray, np.ndarray]:
    """The trace and the time since the last event (s) at every sample of a recording of
    ``n_samples`` samples with events at ``event_indices``: what ``EventMemory`` holds after each."""
    check_positive(fs_hz=fs_hz, tau_s=tau_s, cap_s=cap_s)
    t = np.arange(int(n_samples))
    events = np.sort(np.asarray(event_indices, dtype=int).ravel())
    if events.size and (events[0] < 0 or events[-1] >= n_samples):
        raise ValueError(f"event indices must lie in [0, {n_samples}), got {events[0]} .. {events[-1]}")
    lag = t[:, None] - events[None, :]  # samples since each event (negative: not yet)
    trace = np.where(lag >= 0, np.exp(-np.maximum(lag, 0) / (tau_s * fs_hz)), 0.0).sum(axis=1)
    last = np.searchsorted(events, t, side="right") - 1  # index of the last event at or before t
    since = np.where(last >= 0, (t - events[np.maximum(last, 0)]) / fs_hz if events.size else 0.0, cap_s)
    return trace, np.minimum(since, cap_s)
