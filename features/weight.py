"""Weight from vibration (the weight paper): the grip force rings after a knock at the
frequency of the object on two elastic contacts, so ``m = k_e*T**2/(2*pi**2)`` (eq. 15).

Three ways to read the frequency, listed in ``MASS_METHODS``:

``paper``
    The plain FFT peak, as published.  The paper leaves open what is documented here:
    the window is ``N = 256 = 2**8`` samples (256 ms at 1 kHz; the ring is gone after
    about 300 ms) starting ``skip_samples = 8`` samples after the impulse starts (past the
    striker's 5 ms contact); the mean is removed and nothing else (no taper, no padding);
    the peak is the largest bin above DC, ``nu = k*fs/N``; damping is neglected
    (``omega_n ~ omega_d``, eq. 14).  Its resolution is ``fs/N = 3.9 Hz``.
``interpolated``
    Linear detrend (removes offset and drift), Hann window, zero padding to ``16*N``, the
    largest peak above ``MIN_FREQUENCY_HZ`` = 15 Hz, and a parabola through the
    log-magnitudes of the three bins around it.  Still the damped frequency.
``fit``
    A least-squares fit of ``exp(-s*t)*(a*cos(w*t) + b*sin(w*t)) + c0 + c1*t + c2*exp(-r*t)``
    (the last term: a baseline relaxing after a slip, as a tapered cup's wedge does); the linear coefficients are solved
    exactly for each ``(s, w, r)`` (variable projection) and ``(s, w, r)`` by damped
    Gauss-Newton from the best of a grid over the three largest interpolated peaks, with
    ``w`` kept between 15 Hz and Nyquist and ``r`` between 1 and 500 1/s.  It returns the damping
    ratio and applies ``omega_n = omega_d/sqrt(1 - zeta**2)``, which the paper neglects.

Every result says which window it used and how much to trust it (``quality`` in [0, 1]:
the share of spectral power near the peak for the FFT methods, the fit's R^2 for ``fit``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MASS_METHODS = ("paper", "interpolated", "fit")
PAPER_WINDOW_SAMPLES = 256  # N = 2**8
DEFAULT_SKIP_SAMPLES = 8  # past the striker's contact
MIN_WINDOW_SAMPLES = 32
ZERO_PAD_FACTOR = 16
MIN_FREQUENCY_HZ = 15.0  # below any cup on the hand: 2 kg on the softest paper k_e rings at 13 Hz


@dataclass(frozen=True)
class MassEstimate:
    """One mass estimate and what it was measured from."""

    method: str
    mass_kg: float
    frequency_hz: float  # natural frequency used for the mass (damped one where damping is neglected)
    damped_frequency_hz: float  # frequency of the ringing itself
    damping_ratio: float  # nan where the method does not measure it
    quality: float  # 0 (a guess) to 1 (a clean single ring)
    window_start: int  # index of the first sample used, in the samples passed in
    window_length: int
    fs_hz: float
    stiffness_n_per_m: float

    @property
    def window_s(self) -> tuple[float, float]:
        """The window, in seconds from the first sample passed in."""
        return self.window_start / self.fs_hz, (self.window_start + self.window_length) / self.fs_hz


def frequency_from_mass(mass_kg: float, stiffness_n_per_m: float) -> float:
    """Eq. 15 the other way: the ring of ``mass_kg`` on two contacts of stiffness k_e,
    ``sqrt(2*k_e/m)/(2*pi)`` (Hz)."""
    return math.sqrt(2 * stiffness_n_per_m / mass_kg) / (2 * math.pi)


def mass_from_frequency(frequency_hz: float, stiffness_n_per_m: float) -> float:
    """Eq. 15: ``m = k_e*T**2/(2*pi**2)`` with ``T = 1/frequency``; two contacts of stiffness k_e."""
    return stiffness_n_per_m / (2.0 * math.pi**2 * frequency_hz**2)


def estimate_mass(
    fsr_n,
    fs_hz: float,
    stiffness_n_per_m: float,
    *,
    method: str = "paper",
    skip_samples: int = DEFAULT_SKIP_SAMPLES,
    window_samples: int | None = None,
) -> MassEstimate:
    """Estimate the held mass from the force samples that start at the impulse.

    fsr_n: force samples (N), the first one at the impulse's start.
    fs_hz: sample rate (Hz).
    stiffness_n_per_m: the equivalent stiffness k_e of the object on the hand (N/m).
    method: one of ``MASS_METHODS``.
    skip_samples: samples skipped at the start (the striker's contact).
    window_samples: samples analysed; default 256, or the largest power of two that
        fits for ``paper`` (at least 32).
    """
    if method not in MASS_METHODS:
        raise ValueError(f"method must be one of {MASS_METHODS}, got {method!r}")
    if not (math.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be > 0, got {fs_hz!r}")
    if not (math.isfinite(stiffness_n_per_m) and stiffness_n_per_m > 0):
        raise ValueError(f"stiffness_n_per_m must be > 0 N/m, got {stiffness_n_per_m!r}")
    x = np.asarray(fsr_n, dtype=float).ravel()
    if not 0 <= skip_samples < len(x):
        raise ValueError(f"skip_samples must be in [0, {len(x)}) for {len(x)} samples, got {skip_samples!r}")
    available = len(x) - skip_samples
    if window_samples is None:
        window_samples = min(PAPER_WINDOW_SAMPLES, available)
        if method == "paper":
            window_samples = 2 ** int(math.floor(math.log2(max(window_samples, 1))))
    if not MIN_WINDOW_SAMPLES <= window_samples <= available:
        raise ValueError(
            f"window_samples must be in [{MIN_WINDOW_SAMPLES}, {available}] (samples after skip_samples), got {window_samples}"
        )
    if method == "paper" and window_samples & (window_samples - 1):
        raise ValueError(f"the paper's method needs window_samples = 2**m, got {window_samples}")
    segment = x[skip_samples : skip_samples + window_samples]
    if not np.all(np.isfinite(segment)):
        raise ValueError("fsr_n has NaN or infinite samples in the analysis window")
    if method == "paper":
        freq, quality = _paper_peak(segment, fs_hz)
        natural, damped, zeta = freq, freq, float("nan")
    elif method == "interpolated":
        freq, quality = _interpolated_peak(segment, fs_hz)
        natural, damped, zeta = freq, freq, float("nan")
    else:
        damped, zeta, quality = _damped_sine_fit(segment, fs_hz)
        natural = damped / math.sqrt(1.0 - zeta * zeta) if zeta < 1.0 else float("nan")
    mass = mass_from_frequency(natural, stiffness_n_per_m) if natural > 0 and math.isfinite(natural) else float("nan")
    return MassEstimate(
        method=method,
        mass_kg=mass,
        frequency_hz=natural,
        damped_frequency_hz=damped,
        damping_ratio=zeta,
        quality=quality,
        window_start=skip_samples,
        window_length=window_samples,
        fs_hz=fs_hz,
        stiffness_n_per_m=stiffness_n_per_m,
    )


def _paper_peak(segment: np.ndarray, fs_hz: float) -> tuple[float, float]:
    n = len(segment)
    power = np.abs(np.fft.rfft(segment - segment.mean())) ** 2
    k = int(np.argmax(power[1:])) + 1
    near = power[max(1, k - 1) : k + 2].sum()
    return k * fs_hz / n, float(near / max(power[1:].sum(), 1e-300))


def _detrended(segment: np.ndarray) -> np.ndarray:
    t = np.arange(len(segment), dtype=float)
    slope, intercept = np.polyfit(t, segment, 1)
    return segment - (slope * t + intercept)


def _interpolated_peaks(segment: np.ndarray, fs_hz: float, count: int = 1) -> tuple[list[float], float]:
    """The ``count`` largest interpolated spectral peaks above ``MIN_FREQUENCY_HZ`` (Hz), and the quality of the first."""
    n = len(segment)
    windowed = _detrended(segment) * np.hanning(n)
    padded = ZERO_PAD_FACTOR * n
    magnitude = np.abs(np.fft.rfft(windowed, n=padded))
    lowest = max(ZERO_PAD_FACTOR, int(math.ceil(MIN_FREQUENCY_HZ * padded / fs_hz)))
    band = magnitude[lowest:]
    is_peak = np.r_[False, (band[1:-1] > band[:-2]) & (band[1:-1] >= band[2:]), False]
    order = np.flatnonzero(is_peak)[np.argsort(band[is_peak])[::-1]]
    if len(order) == 0:
        order = np.array([int(np.argmax(band))])
    freqs = []
    for idx in order[:count]:
        k = int(idx) + lowest
        offset = 0.0
        if 0 < k < len(magnitude) - 1:
            a, b, c = np.log(magnitude[k - 1 : k + 2] + 1e-300)
            denom = a - 2 * b + c
            offset = 0.5 * (a - c) / denom if denom != 0 else 0.0
        freqs.append(float((k + offset) * fs_hz / padded))
    power = magnitude**2
    k = int(order[0]) + lowest
    half_width = 2 * ZERO_PAD_FACTOR  # two native bins: the Hann main lobe
    near = power[max(1, k - half_width) : k + half_width + 1].sum()
    return freqs, float(near / max(power[1:].sum(), 1e-300))


def _interpolated_peak(segment: np.ndarray, fs_hz: float) -> tuple[float, float]:
    freqs, quality = _interpolated_peaks(segment, fs_hz)
    return freqs[0], quality


RELAXATION_RATES_PER_S = (5.0, 20.0, 60.0)  # starting rates of the baseline's relaxation after a slip
RELAXATION_RATE_BOUNDS_PER_S = (1.0, 500.0)


def _projection(segment: np.ndarray, t: np.ndarray, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residual and coefficients of the best linear combination for fixed nonlinear parameters.

    ``params`` = (ring decay rate, ring angular frequency, baseline relaxation rate); the
    basis is the decaying cosine and sine, an offset, a drift and a decaying exponential
    (a baseline relaxing after a slip).
    """
    decay, omega, relax = params
    envelope = np.exp(-decay * t)
    basis = np.column_stack([envelope * np.cos(omega * t), envelope * np.sin(omega * t), np.ones_like(t), t, np.exp(-relax * t)])
    coef, *_ = np.linalg.lstsq(basis, segment, rcond=None)
    return segment - basis @ coef, coef


def _cost(segment: np.ndarray, t: np.ndarray, params: np.ndarray) -> float:
    return float(np.sum(_projection(segment, t, params)[0] ** 2))


def _damped_sine_fit(segment: np.ndarray, fs_hz: float, iterations: int = 40) -> tuple[float, float, float]:
    """(damped frequency Hz, damping ratio, R^2) by variable projection and damped Gauss-Newton."""
    t = np.arange(len(segment)) / fs_hz
    starts, _ = _interpolated_peaks(segment, fs_hz, count=3)
    # Start from the spectral peak, damping and relaxation that fit best among a few plausible ones.
    candidates = [
        np.array([z * 2 * math.pi * f, 2 * math.pi * f, rate])
        for f in starts
        for z in (0.005, 0.02, 0.05, 0.1, 0.2, 0.3)
        for rate in RELAXATION_RATES_PER_S
    ]
    costs = [_cost(segment, t, c) for c in candidates]
    params = candidates[int(np.argmin(costs))]
    cost = min(costs)
    low = np.array([0.0, 2 * math.pi * MIN_FREQUENCY_HZ, RELAXATION_RATE_BOUNDS_PER_S[0]])
    high = np.array([np.inf, math.pi * fs_hz, RELAXATION_RATE_BOUNDS_PER_S[1]])  # above Nyquist is an alias
    lam = 1e-3
    for _ in range(iterations):
        r, _ = _projection(segment, t, params)
        steps = np.maximum(1e-6, 1e-6 * np.abs(params)) + 1e-3
        jac = np.empty((len(r), len(params)))
        for j in range(len(params)):
            shifted = params.copy()
            shifted[j] += steps[j]
            jac[:, j] = (_projection(segment, t, shifted)[0] - r) / steps[j]
        jtj = jac.T @ jac
        grad = jac.T @ r
        improved = False
        for _ in range(10):
            try:
                delta = -np.linalg.solve(jtj + lam * np.diag(np.diag(jtj) + 1e-12), grad)
            except np.linalg.LinAlgError:
                break
            trial = np.clip(params + delta, low, high)
            trial_cost = _cost(segment, t, trial)
            if trial_cost < cost:
                params, cost, lam, improved = trial, trial_cost, lam * 0.3, True
                break
            lam *= 10.0
        if not improved or np.all(np.abs(delta) <= 1e-10 * (np.abs(params) + 1e-12)):
            break
    decay, omega = float(params[0]), float(params[1])
    zeta = decay / math.hypot(decay, omega)
    total = float(np.sum((segment - segment.mean()) ** 2))
    r_squared = 1.0 - cost / total if total > 0 else 0.0
    return omega / (2 * math.pi), zeta, max(0.0, r_squared)
