"""Slip from wavelets: Haar energy, the streaming detector, and the grip-decline model."""

import csv
from pathlib import Path

import numpy as np
import pytest
import pywt

from envs import CupParameters, simulate_trial
from envs.scenarios import PAPER_OBJECTS
from eval import PAPER_TABLES
from features import PAPER_A1, PAPER_A2, SlipDetector, fit_grip_decline, haar_d1_energy, predict_grip_decline

SHARED_TABLES = Path(__file__).resolve().parents[1].parent / "shared" / "papers" / "tables"


def test_haar_energy_by_hand():
    # pairs (1,3), (2,2), (0,4): ((b - a)/sqrt 2)^2 = 2, 0, 8; the odd last sample is left out
    np.testing.assert_allclose(haar_d1_energy([1, 3, 2, 2, 0, 4, 9]), [2.0, 0.0, 8.0])


def test_haar_energy_equals_pywt():
    x = np.random.default_rng(0).normal(size=1000)
    np.testing.assert_array_equal(haar_d1_energy(x), pywt.dwt(x, "haar")[1] ** 2)


def streamed_d1sq(detector, x):
    values = []
    for sample in x:
        detector.update(sample)
        if detector.new_pair:
            values.append(detector.d1sq)
    return np.array(values)


def test_streaming_detector_equals_the_batch_function_sample_for_sample():
    record = simulate_trial("plastic", 0.235, 2.0, 6.0, duration_s=0.6, seed=4)
    np.testing.assert_array_equal(streamed_d1sq(SlipDetector(), record.fsr_n), haar_d1_energy(record.fsr_n))


def test_detector_declares_once_per_event_and_releases():
    detector = SlipDetector(threshold=0.01, fs_hz=1000.0, release_ms=4.0)
    quiet, jump = [1.0, 1.0], [1.0, 1.3]  # d1^2 = 0 and 0.045
    samples = quiet * 2 + jump + jump + quiet * 2 + jump
    declared = [detector.update(s) for s in samples]
    # declared on the 2nd sample of the first loud pair; the 2nd loud pair is the same event;
    # two quiet pairs (4 ms) end it; the next loud pair is a new slip.
    assert [i for i, d in enumerate(declared) if d] == [5, 13]
    assert detector.slip_count == 2 and detector.event_d1sq_max == pytest.approx(0.045)
    assert detector.onset_time_s == pytest.approx(0.013)
    assert detector.latency_ms(0.010) == pytest.approx(3.0)
    detector.reset()
    assert detector.slip_count == 0 and detector.onset_time_s is None


def test_bad_detector_arguments_are_named():
    with pytest.raises(ValueError, match="threshold"):
        SlipDetector(threshold=0.0)
    with pytest.raises(ValueError, match="fs_hz"):
        SlipDetector(fs_hz=-1)


def read_table_three():
    with (PAPER_TABLES / "slip_experiments.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    return np.array([float(r["d1sq_max"]) for r in rows]), np.array([float(r["grip_force_decline_N"]) for r in rows])


def test_fit_on_the_papers_table_three_gives_equation_7():
    d1sq, delta_f = read_table_three()
    fit = fit_grip_decline(d1sq, delta_f)
    assert round(fit.a1, 4) == PAPER_A1 == 0.3739
    assert round(fit.a2, 4) == PAPER_A2 == 1.9181
    assert fit.n == 36
    assert fit.total_ss == pytest.approx(4.9523, abs=5e-5)  # S, printed 4.9523
    assert fit.residual_ss == pytest.approx(0.1864, abs=5e-5)  # Q, printed 0.1864
    assert fit.regression_ss == pytest.approx(fit.total_ss - fit.residual_ss)  # S = U + Q; paper prints U = 4.7648
    assert fit.residual_std == pytest.approx(np.sqrt(fit.residual_ss / 34))  # 0.0740; paper prints sqrt(Q/32)
    assert fit.f_statistic == pytest.approx(869.5, abs=0.5)  # paper prints 903.32


def test_prediction_is_equation_7():
    # Table IV's "measured" column is eq. 7 applied to its d1^2 column.
    assert predict_grip_decline(0.0739) == pytest.approx(0.9441, abs=5e-5)
    np.testing.assert_allclose(predict_grip_decline(np.array([0.0139, 0.0207])), [0.3194, 0.4683], atol=5e-5)
    with pytest.raises(ValueError, match="d1sq_max"):
        predict_grip_decline(0.0)


@pytest.mark.skipif(not SHARED_TABLES.exists(), reason="../shared/papers is not beside this checkout")
@pytest.mark.parametrize("name", ["slip_experiments.csv", "slip_model_validation.csv", "weight_experiments.csv", "weight_results.csv"])
def test_packaged_tables_are_the_shared_ones(name):
    assert (PAPER_TABLES / name).read_bytes() == (SHARED_TABLES / name).read_bytes()


def test_detection_rate_false_alarms_and_latency_on_simulated_trials(capsys):
    detected, slips, latencies = 0, 0, []
    for material, _, mass, forces in PAPER_OBJECTS:
        cup = CupParameters.from_material(material, mass)
        margin = mass * 9.81 * (forces[1] / cup.holding_force_n() - 1)
        for factor in (1.5, 2.0, 3.0):
            record = simulate_trial(material, mass, forces[1], min(20.0, factor * margin), duration_s=0.5, seed=1)
            if record.slip_onset_s is None:
                continue
            slips += 1
            detector = SlipDetector(start_time_s=record.time_s[0])
            if any(detector.update(x) for x in record.fsr_n):
                detected += 1
                latencies.append(detector.latency_ms(record.slip_onset_s))
    ramp = np.concatenate([np.linspace(2.0, 6.0, 1000), np.linspace(6.0, 2.0, 1000)])
    false_alarms = 0
    for material, mass in (("metal", 0.42), ("plastic", 0.235), ("paper", 0.105)):
        record = simulate_trial(material, mass, ramp, 0.0, duration_s=2.0, seed=3)
        assert record.slip_onset_s is None
        detector = SlipDetector()
        false_alarms += sum(detector.update(x) for x in record.fsr_n)
    with capsys.disabled():
        print(
            f"\nslip detection: {detected}/{slips} slips detected, latency from the true onset "
            f"{min(latencies):.0f} to {max(latencies):.0f} ms (median {np.median(latencies):.0f}); "
            f"false alarms on load/unload ramps: {false_alarms}"
        )
    assert false_alarms == 0
    # Knocks of 1.5-3 times the friction margin: nearly all slips are declared, typically within
    # the slip paper's 1-6 ms; a slide that starts slowly (rate-and-state friction strengthens
    # with the sliding speed) takes longer (measured: 2-17 ms, median 3).
    assert detected >= 0.9 * slips
    assert np.median(latencies) <= 6
    assert all(-3 <= lat <= 20 for lat in latencies)


def test_batch_declarations_and_d1sq_equal_the_streaming_detector():
    from features import SlipDetector, haar_d1_energy_per_sample, slip_declarations

    rng = np.random.default_rng(3)
    streams = [rng.normal(2.0, 0.05, 3001)]  # noise with occasional crossings, odd length
    bursty = np.full(4000, 2.0)
    for start in (100, 130, 190, 800, 805, 2500):  # events close together and far apart
        bursty[start : start + 6] += rng.normal(0.0, 0.4, 6)
    streams.append(bursty)
    for release_ms in (0.0, 10.0, 50.0):
        for x in streams:
            det = SlipDetector(release_ms=release_ms)
            declared, held = [], []
            for i, v in enumerate(x):
                if det.update(v):
                    declared.append(i)
                held.append(det.d1sq)
            np.testing.assert_array_equal(slip_declarations(x, release_ms=release_ms), declared)
            np.testing.assert_array_equal(haar_d1_energy_per_sample(x), held)
            assert len(declared) > 0
