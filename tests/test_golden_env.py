"""The environment reproduces a recorded set of rollouts exactly.

``tests/data/golden_env.npz`` was recorded with ``tests/data/make_golden_env.py`` when the
shipped policy was trained; a change that alters any observation, reward or ground-truth
value fails here and must be deliberate (re-record, and retrain the shipped policy).
"""

import runpy
from pathlib import Path

import numpy as np

DATA = Path(__file__).with_name("data")


def test_rollouts_match_the_recording(tmp_path):
    fresh = tmp_path / "fresh.npz"
    import sys

    argv = sys.argv
    try:
        sys.argv = ["make_golden_env.py", str(fresh)]
        runpy.run_path(str(DATA / "make_golden_env.py"), run_name="__main__")
    finally:
        sys.argv = argv
    recorded, now = np.load(DATA / "golden_env.npz"), np.load(fresh)
    assert set(recorded.files) == set(now.files)
    for key in recorded.files:
        np.testing.assert_array_equal(now[key], recorded[key], err_msg=key)
