"""FSR 402 on the thumb pad, read by a 16-bit acquisition card at 1 kHz.

The sensor turns the true axial force through the thumb pad into the reading a rig would
log, in newtons after the rig's linear calibration:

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

import numpy as np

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


class FSR402:
    """Stateful sensor: ``reset(rng)`` at the start of a trial, then ``read(force_n)`` per sample."""

    def __init__(self, params: FSRParameters | None = None, *, noise: bool = True) -> None:
        self.params = params or FSRParameters()
        self.params.validate()
        self.noise = noise
        self._lsb_n = self.params.full_scale_n / (2**self.params.adc_bits - 1)
        self._max_code = 2**self.params.adc_bits - 1
        self._noise_block: list[float] = []
        self._noise_index = _NOISE_BLOCK
        self._rng: np.random.Generator | None = None
        self._play_output_n = 0.0
        self._elapsed_s = 0.0

    def reset(self, rng: np.random.Generator, params: FSRParameters | None = None) -> None:
        if params is not None:
            params.validate()
            self.params = params
            self._lsb_n = params.full_scale_n / (2**params.adc_bits - 1)
            self._max_code = 2**params.adc_bits - 1
        self._rng = rng
        self._noise_index = _NOISE_BLOCK
        self._play_output_n = 0.0
        self._elapsed_s = 0.0

    def response_n(self, force_n: float) -> float:
        """Static, noise-free response (steps 1-3): what a perfect ADC would log."""
        p = self.params
        f = max(0.0, force_n)
        if f < p.actuation_force_n:
            f = f * f / p.actuation_force_n
        knee = p.knee_fraction * p.saturation_n
        if f > knee:
            span = p.saturation_n - knee
            f = knee + span * math.tanh((f - knee) / span) if span > 0 else knee
        return f * (1.0 + p.gain_error)

    def read(self, force_n: float, dt_s: float = 1e-3) -> float:
        p = self.params
        # response_n, inlined for the common case: the sensor runs once per sample.
        if p.actuation_force_n <= force_n <= p.knee_fraction * p.saturation_n:
            y = force_n * (1.0 + p.gain_error)
        else:
            y = self.response_n(force_n)
        if p.hysteresis_n > 0.0:
            if y > self._play_output_n + p.hysteresis_n:
                self._play_output_n = y - p.hysteresis_n
            elif y < self._play_output_n - p.hysteresis_n:
                self._play_output_n = y + p.hysteresis_n
            y = self._play_output_n
        self._elapsed_s += dt_s
        if p.drift_n_per_s != 0.0 and y > 0.0:
            y += p.drift_n_per_s * self._elapsed_s
        if self.noise and p.noise_n > 0.0:
            if self._noise_index >= _NOISE_BLOCK:
                if self._rng is None:
                    raise RuntimeError("FSR402.reset(rng) must be called before read() with noise on")
                self._noise_block = self._rng.normal(0.0, p.noise_n, _NOISE_BLOCK).tolist()
                self._noise_index = 0
            y += self._noise_block[self._noise_index]
            self._noise_index += 1
        code = math.floor(y / self._lsb_n + 0.5)  # round half up, as an ADC does
        if code < 0:
            code = 0
        elif code > self._max_code:
            code = self._max_code
        return code * self._lsb_n
