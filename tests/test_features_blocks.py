"""Streaming detectors fed a block at a time (as the observation wrapper feeds a policy
period) end in the same state, and report the same events, as fed sample by sample."""

import numpy as np
import pytest

from envs import simulate_trial
from features import SlipDetector, StreamingMassEstimator
from features.streaming import ImpulseOnsetDetector

FS_HZ = 1000.0


@pytest.fixture(scope="module")
def knocked_trace():
    # Three knocks on a light paper cup: impulses that ring, and slips.
    parts = [simulate_trial("paper", 0.105, 1.0, force, duration_s=0.5, seed=seed).fsr_n for seed, force in enumerate((2.0, 4.0, 3.0))]
    return np.concatenate(parts)


def chunks(values, seed):
    """``values`` cut into pieces of 1 to 25 samples (random, some of one sample)."""
    rng = np.random.default_rng(seed)
    pieces, start = [], 0
    while start < len(values):
        size = int(rng.integers(1, 26))
        pieces.append(values[start : start + size])
        start += size
    return pieces


def slip_state(detector):
    return (detector.sample_index, detector.d1sq, detector.new_pair, detector.in_event, detector.event_d1sq_max, detector.slip_count, detector.onset_time_s)


@pytest.mark.parametrize("seed", [0, 1])
def test_slip_detector_block_equals_sample_by_sample(knocked_trace, seed):
    values = knocked_trace.tolist()
    one, block = SlipDetector(), SlipDetector()
    for piece in chunks(values, seed):
        # a block's count is the number of its samples that update() declares on, and the
        # state after it is the state after its last sample
        assert block.update_block(piece) == sum(one.update(x) for x in piece)
        assert slip_state(block) == slip_state(one)
    assert one.slip_count >= 2  # the knocks slip the cup


@pytest.mark.parametrize("seed", [0, 1])
def test_mass_estimator_and_onsets_block_equal_sample_by_sample(knocked_trace, seed):
    values = knocked_trace.tolist()
    one, block = StreamingMassEstimator(FS_HZ, 20000.0), StreamingMassEstimator(FS_HZ, 20000.0)
    estimates_one, estimates_block = [], []
    for x in values:
        latest = one.update(x)
        if not estimates_one or latest is not estimates_one[-1]:
            estimates_one.append(latest)
    for piece in chunks(values, seed):
        latest = block.update_block(piece)
        if not estimates_block or latest is not estimates_block[-1]:
            estimates_block.append(latest)
    assert one.n_estimates == block.n_estimates >= 3  # one per knock
    assert [repr(e) for e in estimates_one if e] == [repr(e) for e in estimates_block if e]  # repr: nan == nan
    assert one.latest_onset_index == block.latest_onset_index

    onsets_one, onsets_block = ImpulseOnsetDetector(), ImpulseOnsetDetector()
    flagged_one = [i for i, x in enumerate(values) if onsets_one.update(x)]
    flagged_block, offset = [], 0
    for piece in chunks(values, seed):
        flagged_block += [offset + p for p in onsets_block.update_block(piece)]
        offset += len(piece)
    assert flagged_one == flagged_block and len(flagged_one) >= 3
