"""FSR 402 model against hand-computed readings."""

import numpy as np
import pytest

from envs import FSR402, FSRParameters

LSB_N = 25.0 / 65535  # 16-bit ADC over 25 N


def quantised(value_n):
    return round(value_n / LSB_N) * LSB_N


def test_linear_range_reads_the_force_to_one_lsb():
    fsr = FSR402(noise=False)
    fsr.reset(np.random.default_rng(0))
    for force in (0.2, 1.0, 3.3, 12.0):
        assert fsr.read(force) == pytest.approx(quantised(force), abs=1e-12)
        assert abs(fsr.read(force) - force) <= LSB_N / 2 + 1e-12


def test_below_actuation_fades_in_quadratically_and_saturates_smoothly():
    fsr = FSR402(noise=False)
    assert fsr.response_n(0.1) == pytest.approx(0.1 * 0.1 / 0.2)
    assert fsr.response_n(0.0) == 0.0 and fsr.response_n(-1.0) == 0.0
    high = [fsr.response_n(f) for f in (17.0, 19.0, 25.0, 100.0)]
    assert all(a < b for a, b in zip(high, high[1:]))
    assert high[-1] <= 20.0
    knee = 0.85 * 20.0
    assert fsr.response_n(knee) == pytest.approx(knee)


def test_gain_error_scales_the_reading():
    fsr = FSR402(FSRParameters(gain_error=0.04), noise=False)
    assert fsr.response_n(5.0) == pytest.approx(5.2)


def test_hysteresis_is_a_play_operator():
    fsr = FSR402(FSRParameters(hysteresis_n=0.1), noise=False)
    fsr.reset(np.random.default_rng(0))
    up = [fsr.read(f) for f in (1.0, 2.0)]
    down = [fsr.read(f) for f in (1.95, 1.85, 1.5)]
    # Rising: output trails by 0.1 N.  Falling: it holds until the force is 0.1 N below it.
    assert up == pytest.approx([quantised(0.9), quantised(1.9)], abs=1e-12)
    assert down == pytest.approx([quantised(1.9), quantised(1.9), quantised(1.6)], abs=1e-12)


def test_drift_grows_with_time_under_load():
    fsr = FSR402(FSRParameters(drift_n_per_s=0.5), noise=False)
    fsr.reset(np.random.default_rng(0))
    readings = [fsr.read(2.0) for _ in range(1000)]
    assert readings[-1] - readings[0] == pytest.approx(0.5 * 0.999, abs=2 * LSB_N)


def test_noise_comes_from_the_given_generator():
    def trace(seed):
        fsr = FSR402(FSRParameters(noise_n=0.01))
        fsr.reset(np.random.default_rng(seed))
        return np.array([fsr.read(3.0) for _ in range(5000)])

    a, b, c = trace(1), trace(1), trace(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.std() == pytest.approx(0.01, rel=0.05)
    assert a.mean() == pytest.approx(3.0, abs=0.001)


@pytest.mark.parametrize("field,value", [("noise_n", -1.0), ("saturation_n", 0.0), ("adc_bits", 2), ("gain_error", float("nan"))])
def test_bad_sensor_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        FSR402(FSRParameters(**{field: value}))
