"""Mass from vibration: the three methods on hand-made signals and on simulated trials."""

import math

import numpy as np
import pytest

from envs import CupParameters, simulate_trial
from envs.scenarios import PAPER_OBJECTS
from features import MASS_METHODS, ImpulseOnsetDetector, StreamingMassEstimator, estimate_mass, mass_from_frequency

FS_HZ = 1000.0
FREQUENCIES_HZ = (40.0, 80.0, 150.0, 220.0, 300.0)
DAMPING_RATIOS = (0.01, 0.05, 0.1, 0.2)
SNRS_DB = (10, 20, 30, 40)


def test_mass_from_frequency_is_equation_15():
    # m = k_e T^2 / (2 pi^2): 107117 N/m ringing at 113.67 Hz is the 0.42 kg metal cup.
    assert mass_from_frequency(113.67, 107117.0) == pytest.approx(107117.0 / (2 * math.pi**2 * 113.67**2))
    assert mass_from_frequency(113.67, 107117.0) == pytest.approx(0.420, abs=5e-4)


def test_paper_method_is_exact_on_a_bin_centred_sine():
    f = 10 * FS_HZ / 256  # bin 10 of a 256-point FFT: 39.0625 Hz
    x = 1.5 + 0.2 * np.sin(2 * np.pi * f * np.arange(300) / FS_HZ)
    est = estimate_mass(x, FS_HZ, 9738.0, method="paper", skip_samples=8)
    assert est.frequency_hz == f and est.window_start == 8 and est.window_length == 256
    assert est.mass_kg == pytest.approx(9738.0 / (2 * math.pi**2 * f**2))
    assert math.isnan(est.damping_ratio) and est.quality > 0.99


def synthetic_ring(rng, f_n, zeta, snr_db, n=264):
    """Damped sine at natural frequency f_n, with offset 2 N, drift 0.5 N/s and white noise."""
    t = np.arange(n) / FS_HZ
    ring = np.exp(-zeta * 2 * np.pi * f_n * t) * np.cos(2 * np.pi * f_n * math.sqrt(1 - zeta**2) * t + rng.uniform(0, 2 * np.pi))
    signal_power = np.mean(ring[8:] ** 2)  # over the analysed window
    noise = rng.normal(0.0, math.sqrt(signal_power / 10 ** (snr_db / 10)), n)
    return ring + noise + 2.0 + 0.5 * t


def frequency_error_table():
    """Median relative error (%) of the natural frequency, per method, SNR, frequency and damping."""
    rng = np.random.default_rng(0)
    table = {}
    for snr in SNRS_DB:
        for f in FREQUENCIES_HZ:
            for zeta in DAMPING_RATIOS:
                errors = {m: [] for m in MASS_METHODS}
                for _ in range(5):
                    x = synthetic_ring(rng, f, zeta, snr)
                    for m in MASS_METHODS:
                        errors[m].append(abs(estimate_mass(x, FS_HZ, 1e5, method=m).frequency_hz / f - 1) * 100)
                for m in MASS_METHODS:
                    table[(m, snr, f, zeta)] = float(np.median(errors[m]))
    return table


def test_frequency_error_table_on_synthetic_damped_sines(capsys):
    table = frequency_error_table()
    with capsys.disabled():
        print("\nmedian |frequency error| % (columns: f Hz / zeta)")
        print(" " * 18 + " ".join(f"{f:>3.0f}/{z:<4}" for f in FREQUENCIES_HZ for z in DAMPING_RATIOS))
        for snr in SNRS_DB:
            for m in MASS_METHODS:
                print(f"{snr:>2} dB {m:<12}" + " ".join(f"{table[(m, snr, f, z)]:8.2f}" for f in FREQUENCIES_HZ for z in DAMPING_RATIOS))
    worst_at_30 = {m: max(table[(m, 30, f, z)] for f in FREQUENCIES_HZ for z in DAMPING_RATIOS) for m in MASS_METHODS}
    best = min(worst_at_30, key=worst_at_30.get)
    assert best == "fit"
    assert worst_at_30[best] <= 1.0
    for snr in SNRS_DB:
        for f in FREQUENCIES_HZ:
            for z in DAMPING_RATIOS:
                assert table[(best, snr, f, z)] < table[("paper", snr, f, z)], (snr, f, z)


def test_fit_measures_damping_and_corrects_the_natural_frequency():
    t = np.arange(264) / FS_HZ
    f_n, zeta = 60.0, 0.15
    x = np.exp(-zeta * 2 * np.pi * f_n * t) * np.sin(2 * np.pi * f_n * math.sqrt(1 - zeta**2) * t)
    est = estimate_mass(x, FS_HZ, 1e4, method="fit")
    assert est.damping_ratio == pytest.approx(zeta, rel=1e-4)
    assert est.damped_frequency_hz == pytest.approx(f_n * math.sqrt(1 - zeta**2), rel=1e-5)
    assert est.frequency_hz == pytest.approx(f_n, rel=1e-5)
    assert est.quality > 0.999


def test_mass_error_of_each_method_on_simulated_table_one_objects(capsys):
    errors = {m: [] for m in MASS_METHODS}
    rows = []
    for material, group, mass, forces in PAPER_OBJECTS:
        k_e = CupParameters.from_material(material, mass).stiffness_n_per_m
        estimates = {m: [] for m in MASS_METHODS}
        for seed in range(4):
            # On the axis, as the weight paper's knocks (its Fig. 3).
            record = simulate_trial(material, mass, forces[1], 2.0, duration_s=0.5, seed=seed, striker_hit="axis")
            start = int(round(record.impulse_time_s * FS_HZ))
            for m in MASS_METHODS:
                estimates[m].append(estimate_mass(record.fsr_n[start:], FS_HZ, k_e, method=m).mass_kg)
        rel = {m: 100 * abs(np.mean(v) / mass - 1) for m, v in estimates.items()}
        rows.append((group, mass, forces[1], rel))
        for m in MASS_METHODS:
            errors[m].append(rel[m])
    with capsys.disabled():
        print("\nmass error % (2 N knock, mid-range grasp force, mean of 4 noisy trials)")
        for group, mass, force, rel in rows:
            print(f"  {group} {mass:.3f} kg at {force} N: " + "  ".join(f"{m} {rel[m]:.2f}" for m in MASS_METHODS))
        print("  mean: " + "  ".join(f"{m} {np.mean(errors[m]):.2f}" for m in MASS_METHODS))
    assert max(errors["paper"]) <= 10.0  # the paper's claim
    best = min(("interpolated", "fit"), key=lambda m: np.mean(errors[m]))
    assert max(errors[best]) <= 2.0
    assert np.mean(errors[best]) < 0.5 * np.mean(errors["paper"])


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"method": "wavelet"}, "method"),
        ({"window_samples": 16}, "window_samples"),
        ({"method": "paper", "window_samples": 200}, "2\\*\\*m"),
        ({"skip_samples": 400}, "skip_samples"),
    ],
)
def test_bad_estimate_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        estimate_mass(np.zeros(300), FS_HZ, 1e4, **kwargs)


def test_bad_stiffness_is_named():
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        estimate_mass(np.zeros(300), FS_HZ, 0.0)


def same_estimate(a, b):
    return all(x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)) for x, y in zip(a.__dict__.values(), b.__dict__.values()))


@pytest.mark.parametrize("method", MASS_METHODS)
def test_streaming_estimator_equals_the_batch_call_and_holds_between_impulses(method):
    record = simulate_trial("metal", 0.62, 4.0, 2.0, duration_s=0.8, seed=2)
    stream = StreamingMassEstimator(FS_HZ, 107117.0, method=method)
    seen = [stream.update(x) for x in record.fsr_n]
    onset = stream.latest_onset_index
    assert stream.n_estimates == 1 and abs(onset - 200) <= 3
    batch = estimate_mass(record.fsr_n[onset : onset + 264], FS_HZ, 107117.0, method=method)
    assert same_estimate(stream.latest, batch)
    first = next(i for i, e in enumerate(seen) if e is not None)
    assert first == onset + 263 and all(same_estimate(e, batch) for e in seen[first:])
    assert abs(stream.latest.mass_kg / 0.62 - 1) < 0.1


def test_onset_detector_finds_knocks_and_ignores_load_ramps(capsys):
    found = {}
    for material, group, mass, forces in PAPER_OBJECTS:
        # On the axis, as the weight paper's knocks (its Fig. 3).
        record = simulate_trial(material, mass, forces[1], 4.0, duration_s=0.5, seed=1, striker_hit="axis")
        detector = ImpulseOnsetDetector()
        found[group] = [i for i, x in enumerate(record.fsr_n) if detector.update(x)]
    ramp = np.concatenate([np.linspace(2.0, 6.0, 1000), np.linspace(6.0, 2.0, 1000)])
    false_onsets = 0
    for material, mass in (("metal", 0.42), ("plastic", 0.235), ("paper", 0.105)):
        record = simulate_trial(material, mass, ramp, 0.0, duration_s=2.0, seed=3)
        detector = ImpulseOnsetDetector()
        false_onsets += sum(detector.update(x) for x in record.fsr_n)
    with capsys.disabled():
        print(f"\nonset samples of a 4 N knock at sample 200: {found}; onsets on load ramps: {false_onsets}")
    assert false_onsets == 0
    for group, hits in found.items():
        assert len(hits) == 1 and 198 <= hits[0] <= 206, group


def test_frequency_from_mass_is_eq15_the_other_way():
    from features import frequency_from_mass, mass_from_frequency

    # The shared papers' README: 0.420 kg metal -> 113.7 Hz, 0.235 kg plastic -> 90.9 Hz, 0.105 kg paper -> 68.5 Hz.
    assert frequency_from_mass(0.420, 107117.0) == pytest.approx(113.7, abs=0.05)
    assert frequency_from_mass(0.235, 38343.0) == pytest.approx(90.9, abs=0.05)
    assert frequency_from_mass(0.105, 9738.0) == pytest.approx(68.5, abs=0.05)
    assert mass_from_frequency(frequency_from_mass(0.3, 20000.0), 20000.0) == pytest.approx(0.3, rel=1e-12)
