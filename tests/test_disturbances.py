"""Striker pulses and the ground-truth slip onset, against hand-computed values."""

import math

import pytest

from envs.disturbances import Impulse, Pour, SlipOnsetTracker, validate_impulse


def test_impulse_is_a_half_sine():
    imp = Impulse(time_s=0.1, peak_force_n=4.0, duration_s=0.004)
    assert imp.force_n(0.0999) == 0.0
    assert imp.force_n(0.101) == pytest.approx(4.0 * math.sin(math.pi / 4))
    assert imp.force_n(0.102) == pytest.approx(4.0)
    assert imp.force_n(0.104) == pytest.approx(0.0, abs=1e-9)
    assert imp.force_n(0.1041) == 0.0


def test_pour_rate_is_on_only_during_the_pour():
    pour = Pour(start_s=0.2, duration_s=0.1, rate_kg_s=0.3)
    assert [pour.rate_at(t) for t in (0.19, 0.2, 0.29, 0.31)] == [0.0, 0.3, 0.3, 0.0]


def test_slip_onset_is_the_start_of_the_first_run_past_the_threshold():
    tracker = SlipOnsetTracker(threshold_m=20e-6)
    slid = [0, 5e-6, 5e-6, 0, 8e-6, 8e-6, 8e-6, 8e-6, 0, 0, 30e-6]
    confirmed = [tracker.update(s, 0.001 * k) for k, s in enumerate(slid)]
    # The first run (10 um) is a micro-slip; the second starts at 4 ms and passes 20 um at 6 ms.
    assert confirmed == [None, None, None, None, None, None, 0.004, None, None, None, 0.010]
    assert tracker.first_onset_s == 0.004 and tracker.onsets_s == [0.004, 0.010]
    tracker.reset()
    assert tracker.first_onset_s is None


@pytest.mark.parametrize("peak,duration,name", [(-1.0, 0.005, "impulse_n"), (25.0, 0.005, "impulse_n"), (2.0, 0.0, "impulse_duration_s")])
def test_bad_impulses_are_rejected_by_name(peak, duration, name):
    with pytest.raises(ValueError, match=name):
        validate_impulse(peak, duration)
