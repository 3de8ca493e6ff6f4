"""The disturbance memory: hand-computed traces, streaming equal to batch, and the observation group."""

import math

import gymnasium as gym
import numpy as np
import pytest

import envs
from features.events import EventMemory, event_memory


def test_one_event_decays_as_exp_minus_t_over_tau():
    memory = EventMemory(fs_hz=1000.0, tau_s=0.5, cap_s=1.0)
    memory.update_block(10, [4])  # the event is 5 samples before the block's last one
    assert memory.trace == pytest.approx(math.exp(-5 / 500))
    assert memory.since_s == pytest.approx(0.005)
    memory.update_block(995)
    assert memory.trace == pytest.approx(math.exp(-1000 / 500))
    assert memory.since_s == 1.0  # 1.0 s exactly: the cap
    memory.update_block(10)
    assert memory.since_s == 1.0


def test_before_any_event_the_time_since_is_the_cap_and_the_trace_zero():
    memory = EventMemory(cap_s=0.7)
    memory.update_block(250)
    assert memory.trace == 0.0 and memory.since_s == 0.7


def test_a_steady_rate_holds_the_trace_near_rate_times_tau():
    memory = EventMemory(fs_hz=1000.0, tau_s=1.0)
    for _ in range(30):  # 3 events a second for 10 s, one per 333-sample block
        memory.update_block(333, [0])
    # the sum of a geometric series: 1 / (1 - exp(-0.333)) at the sample of an event
    assert memory.trace == pytest.approx(math.exp(-332 / 1000) / (1 - math.exp(-333 / 1000)), rel=1e-3)
    assert 2.5 < memory.trace < 3.5


def test_streaming_equals_batch_at_every_block_end():
    rng = np.random.default_rng(0)
    n = 3000
    events = np.sort(rng.choice(n, size=25, replace=False))
    trace, since = event_memory(events, n, tau_s=0.3, cap_s=0.4)
    memory = EventMemory(tau_s=0.3, cap_s=0.4)
    start = 0
    while start < n:
        size = int(rng.integers(1, 40))
        stop = min(start + size, n)
        inside = [int(e - start) for e in events if start <= e < stop]
        memory.update_block(stop - start, inside)
        assert memory.trace == pytest.approx(trace[stop - 1], rel=1e-9, abs=1e-12)
        assert memory.since_s == pytest.approx(since[stop - 1])
        start = stop


@pytest.mark.parametrize("kwargs", [{"tau_s": 0}, {"cap_s": -1}, {"fs_hz": float("nan")}, {"tau_s": "1"}])
def test_bad_arguments_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        EventMemory(**kwargs)


def test_an_event_outside_its_block_is_refused():
    with pytest.raises(ValueError, match="outside the block"):
        EventMemory().update_block(10, [10])


def test_the_events_group_is_the_batch_memory_of_the_detectors_on_the_whole_stream():
    from features import ImpulseOnsetDetector, SlipDetector

    env = gym.make(envs.ENV_ID, scenario="stress", feature_groups="fsr_window,events", pour_probability=0.0)
    obs, _ = env.reset(seed=5)
    assert obs.shape == (32 + 5 + 4,)
    assert list(obs[-4:]) == [0.0, 1.0, 0.0, 1.0]  # nothing yet: no trace, "long ago"
    stream = list(obs[:32])  # the settled grasp the wrapper warms its detectors up on
    scheduled = 0
    for _ in range(200):
        obs, _, terminated, truncated, info = env.step(np.array([2.0], dtype=np.float32))
        stream += list(obs[32 - info["samples"] : 32])
        scheduled += sum(1 for e in info["disturbance_events"] if e.get("kind") == "impulse")
        if terminated or truncated:
            break
    onset, slip = ImpulseOnsetDetector(), SlipDetector()
    knocks = [i for i, x in enumerate(stream) if onset.update(float(x))]
    slips = [i for i, x in enumerate(stream) if slip.update(float(x))]
    assert scheduled >= 3 and len(knocks) >= 3 and slips
    for (trace, since), value in zip((event_memory(knocks, len(stream)), event_memory(slips, len(stream))), (obs[-4:-2], obs[-2:])):
        assert value[0] == pytest.approx(trace[-1], rel=1e-5) and value[1] == pytest.approx(since[-1], abs=1e-6)


def test_the_slip_detector_reports_where_in_a_block_it_declared_each_slip():
    from features.slip import SlipDetector

    rng = np.random.default_rng(1)
    signal = 2.0 + 0.002 * rng.standard_normal(1200)
    for start in (101, 437, 901):  # three sharp drops inside a Haar pair (odd index), each a slip event
        signal[start:] -= 0.4
    one_by_one = SlipDetector()
    declared = [i for i, x in enumerate(signal) if one_by_one.update(float(x))]
    assert len(declared) == 3
    blocks, found, start = SlipDetector(), [], 0
    for size in (7, 300, 1, 64, 828):
        blocks.update_block(signal[start : start + size].tolist())
        found += [start + p for p in blocks.declared_positions]
        start += size
    assert found == declared
