"""Stiffness from a squeeze: the line fit by hand, and the simulated squeeze test."""

import numpy as np
import pytest

from envs import CupParameters
from envs.trial import squeeze_calibration
from features import estimate_stiffness


def test_line_fit_by_hand():
    x = np.array([0.0, 1e-4, 2e-4, 3e-4])
    est = estimate_stiffness(1000.0 * x + 2.0, x)
    assert est.stiffness_n_per_m == pytest.approx(1000.0) and est.offset_n == pytest.approx(2.0)
    assert est.r_squared == pytest.approx(1.0) and est.n == 4


@pytest.mark.parametrize("force,disp,match", [([1, 2], [0, 1], "at least 3"), ([1, 2, 3], [0, 1], "same length"), ([1, 2, 3], [1, 1, 1], "does not change")])
def test_bad_squeezes_are_named(force, disp, match):
    with pytest.raises(ValueError, match=match):
        estimate_stiffness(force, disp)


@pytest.mark.parametrize("material,mass_kg", [("metal", 0.42), ("plastic", 0.235), ("paper", 0.105)])
def test_squeeze_recovers_the_equivalent_stiffness(material, mass_kg):
    cal = squeeze_calibration(material, mass_kg, seed=1)
    truth = CupParameters.from_material(material, mass_kg).stiffness_n_per_m
    assert cal.stiffness_n_per_m == pytest.approx(truth, rel=0.02)
    assert cal.r_squared > 0.999
