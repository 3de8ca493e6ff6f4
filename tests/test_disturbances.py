"""Striker pulses and the ground-truth slip onset, against hand-computed values."""

import math

import pytest

from envs.disturbances import Impulse, Pour, SlipOnsetTracker, first_sample_reached, striker_force_per_sample, validate_impulse
from envs.layout import SAMPLE_PERIOD_S


def test_impulse_is_a_half_sine():
    imp = Impulse(time_s=0.1, peak_force_n=4.0, duration_s=0.004)
    assert imp.force_n(0.0999) == 0.0
    assert imp.force_n(0.101) == pytest.approx(4.0 * math.sin(math.pi / 4))
    assert imp.force_n(0.102) == pytest.approx(4.0)
    assert imp.force_n(0.104) == pytest.approx(0.0, abs=1e-9)
    assert imp.force_n(0.1041) == 0.0


def test_each_sample_holds_the_striker_force_at_its_middle():
    # A 4 ms, 2 N hit from 200.3 ms: sample k covers [k, k+1) ms and reads the pulse at k + 0.5 ms.
    hit = Impulse(time_s=0.2003, peak_force_n=2.0, duration_s=0.004)
    force = striker_force_per_sample([hit], 210, SAMPLE_PERIOD_S)
    expected = {k: 2.0 * math.sin(math.pi * (k + 0.5 - 200.3) / 4.0) for k in range(200, 204)}
    assert [k for k in range(210) if force[k] != 0.0] == [200, 201, 202, 203]
    for k, value in expected.items():
        assert force[k] == pytest.approx(value)
    # Two hits that overlap add; one past the end of the trial is cut off, not an error.
    both = striker_force_per_sample([hit, Impulse(0.2013, 1.0, 0.004), Impulse(0.2092, 5.0, 0.005)], 210, SAMPLE_PERIOD_S)
    assert both[201] == pytest.approx(expected[201] + math.sin(math.pi * 0.2 / 4.0))
    assert len(both) == 210 and both[209] == pytest.approx(5.0 * math.sin(math.pi * 0.3 / 5.0))


def test_an_input_first_reaches_the_first_sample_whose_middle_is_past_it():
    # From 200.3 ms the hit reaches sample 200 (its middle, 200.5 ms, is inside the hit); from
    # 200.7 ms it first reaches 201; from 200 ms exactly, sample 200.
    assert first_sample_reached(0.2003, SAMPLE_PERIOD_S) == 200
    assert first_sample_reached(0.2007, SAMPLE_PERIOD_S) == 201
    assert first_sample_reached(0.2, SAMPLE_PERIOD_S) == 200


def test_a_trial_first_differs_from_a_calm_one_at_the_first_sample_the_hit_reaches():
    from envs.trial import simulate_trial

    calm = simulate_trial("plastic", 0.3, 3.0, 0.0, duration_s=0.21, noise=False)
    for knock_s in (0.2003, 0.2007):
        hit = simulate_trial("plastic", 0.3, 3.0, 2.0, duration_s=0.21, impulse_time_s=knock_s, noise=False)
        differ = [k for k in range(len(hit.true_force_n)) if hit.true_force_n[k] != calm.true_force_n[k]]
        assert differ[0] == first_sample_reached(knock_s, SAMPLE_PERIOD_S)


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
