"""FSR 402 on the thumb pad, read by a 16-bit acquisition card at 1 kHz.

The sensor turns the true load along its axis (the thumb pad's force along the FSR's
tilted axis) into the reading a rig would log, in newtons after the rig's linear
calibration:

1. below the actuation force the polymer barely conducts, so the reading fades in
   quadratically (continuous, no step at the threshold);
2. conductance is roughly linear in force up to the knee, then saturates smoothly at
   ``saturation_n``;
3. a per-sensor gain error (calibration off by a few percent);
4. optional hysteresis: a play (backlash) operator of half-width ``hysteresis_n``, so the
   reading lags by that much when the force reverses;
5. optional drift: the reading creeps by ``drift_n_per_s`` under load (FSR creep);
6. additive white noise of standard deviation ``noise_n``;
7. quantisation to ``adc_bits`` over ``[0, full_scale_n]``.

All randomness comes from the generator passed to :meth:`FSR402.reset`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from envs.layout import (
    FSR_ACTUATION, FSR_DRIFT, FSR_GAIN, FSR_HYSTERESIS, FSR_KNEE, FSR_LSB, FSR_MAX_CODE, FSR_NOISE_ON, FSR_SATURATION,
    FSR_STATE_ELAPSED_S, FSR_STATE_NOISE_INDEX, FSR_STATE_PLAY_N, N_FSR_PARAMS, N_FSR_STATE, SAMPLE_PERIOD_S,
)

_NOISE_BLOCK = 4096  # noise is drawn this many samples at a time


@dataclass(frozen=True)
class FSRParameters:
    """Sensor and acquisition parameters (defaults: FSR 402 datasheet and the PXIe-6363)."""

    actuation_force_n: float = 0.2  # the 402's usable range starts here ...
    saturation_n: float = 20.0  # ... and ends here
    knee_fraction: float = 0.85  # linear up to this fraction of saturation_n
    gain_error: float = 0.0  # relative calibration error, e.g. 0.03 for +3 %
    hysteresis_n: float = 0.0  # half-width of the play operator (N)
    drift_n_per_s: float = 0.0  # creep of the reading under load (N/s)
    noise_n: float = 0.005  # white noise standard deviation (N)
    adc_bits: int = 16  # acquisition resolution
    full_scale_n: float = 25.0  # force at the ADC's full scale (N)

    def validate(self) -> None:
        checks = {
            "actuation_force_n": (0.0, 5.0),
            "saturation_n": (1.0, 200.0),
            "knee_fraction": (0.1, 1.0),
            "gain_error": (-0.5, 0.5),
            "hysteresis_n": (0.0, 5.0),
            "drift_n_per_s": (-5.0, 5.0),
            "noise_n": (0.0, 5.0),
            "full_scale_n": (1.0, 500.0),
        }
        for name, (low, high) in checks.items():
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f"FSR {name} must be in [{low}, {high}], got {value!r}")
        if not 4 <= self.adc_bits <= 24:
            raise ValueError(f"FSR adc_bits must be in [4, 24], got {self.adc_bits!r}")




@numba.njit(cache=True, nogil=True)
def _response(params, force_n):  # pragma: no cover - jitted
    f = max(0.0, force_n)
    act = params[FSR_ACTUATION]
    if f < act:
        f = f * f / act
    knee = params[FSR_KNEE] * params[FSR_SATURATION]
    if f > knee:
        span = params[FSR_SATURATION] - knee
        f = knee + span * math.tanh((f - knee) / span) if span > 0 else knee
    return f * (1.0 + params[FSR_GAIN])


@numba.njit(cache=True, nogil=True)
def fsr_read(params, state, noise_block, force_n, dt_s):  # pragma: no cover - jitted
    """One reading (steps 1-7 of the module docstring).  ``state`` carries the play
    operator, the elapsed time and the position in ``noise_block``, which the caller
    refills (``FSR402``) before it runs out.  Compiled, so the environment's sample loop
    (``envs.interface.advance_period``) and Python callers share one implementation."""
    if params[FSR_ACTUATION] <= force_n <= params[FSR_KNEE] * params[FSR_SATURATION]:
        y = force_n * (1.0 + params[FSR_GAIN])
    else:
        y = _response(params, force_n)
    h = params[FSR_HYSTERESIS]
    if h > 0.0:
        if y > state[FSR_STATE_PLAY_N] + h:
            state[FSR_STATE_PLAY_N] = y - h
        elif y < state[FSR_STATE_PLAY_N] - h:
            state[FSR_STATE_PLAY_N] = y + h
        y = state[FSR_STATE_PLAY_N]
    state[FSR_STATE_ELAPSED_S] += dt_s
    if params[FSR_DRIFT] != 0.0 and y > 0.0:
        y += params[FSR_DRIFT] * state[FSR_STATE_ELAPSED_S]
    if params[FSR_NOISE_ON] != 0.0:
        i = int(state[FSR_STATE_NOISE_INDEX])
        y += noise_block[i]
        state[FSR_STATE_NOISE_INDEX] = i + 1
    lsb = params[FSR_LSB]
    code = math.floor(y / lsb + 0.5)  # round half up, as an ADC does
    if code < 0:
        code = 0
    elif code > params[FSR_MAX_CODE]:
        code = params[FSR_MAX_CODE]
    return code * lsb


class FSR402:
    """Stateful sensor: ``reset(rng)`` at the start of a trial, then ``read(force_n)`` per sample."""

    def __init__(self, params: FSRParameters | None = None, *, noise: bool = True) -> None:
        self.noise = noise
        self.state = np.zeros(N_FSR_STATE)
        self.noise_block = np.zeros(_NOISE_BLOCK)
        self._rng: np.random.Generator | None = None
        self._set_params(params or FSRParameters())
        self.state[FSR_STATE_NOISE_INDEX] = _NOISE_BLOCK

    def _set_params(self, params: FSRParameters) -> None:
        params.validate()
        self.params = params
        max_code = 2**params.adc_bits - 1
        vector = np.zeros(N_FSR_PARAMS)
        vector[FSR_ACTUATION] = params.actuation_force_n
        vector[FSR_SATURATION] = params.saturation_n
        vector[FSR_KNEE] = params.knee_fraction
        vector[FSR_GAIN] = params.gain_error
        vector[FSR_HYSTERESIS] = params.hysteresis_n
        vector[FSR_DRIFT] = params.drift_n_per_s
        vector[FSR_NOISE_ON] = 1.0 if (self.noise and params.noise_n > 0.0) else 0.0
        vector[FSR_LSB] = params.full_scale_n / max_code
        vector[FSR_MAX_CODE] = max_code
        self.vector = vector

    def reset(self, rng: np.random.Generator, params: FSRParameters | None = None) -> None:
        if params is not None:
            self._set_params(params)
        self._rng = rng
        self.state[:] = 0.0
        self.state[FSR_STATE_NOISE_INDEX] = _NOISE_BLOCK

    def refill_noise(self) -> None:
        """Draw the next block of noise (the sensor's only use of the generator)."""
        if self._rng is None:
            raise RuntimeError("FSR402.reset(rng) must be called before read() with noise on")
        self.noise_block = self._rng.normal(0.0, self.params.noise_n, _NOISE_BLOCK)
        self.state[FSR_STATE_NOISE_INDEX] = 0

    def response_n(self, force_n: float) -> float:
        """Static, noise-free response (steps 1-3): what a perfect ADC would log."""
        return float(_response(self.vector, float(force_n)))

    def read(self, force_n: float, dt_s: float = SAMPLE_PERIOD_S) -> float:
        if self.vector[FSR_NOISE_ON] != 0.0 and self.state[FSR_STATE_NOISE_INDEX] >= _NOISE_BLOCK:
            self.refill_noise()
        return fsr_read(self.vector, self.state, self.noise_block, float(force_n), dt_s)
