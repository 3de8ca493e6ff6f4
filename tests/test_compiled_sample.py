"""The compiled sample path (numba calling MuJoCo's C mj_step) equals the Python-bindings path."""

import numpy as np
import pytest

from envs import CupParameters, HandSimulator
from envs import interface


@pytest.mark.skipif(not interface.HAVE_COMPILED_SAMPLE, reason="MuJoCo's shared library was not found")
@pytest.mark.parametrize("material,mass,grasp,knock", [("metal", 0.42, 1.0, 4.0), ("paper", 0.105, 0.5, 2.0)])
def test_compiled_and_python_stepping_agree_exactly(material, mass, grasp, knock):
    traces = []
    for compiled in (True, False):
        sim = HandSimulator(compiled_sample=compiled)
        assert sim.compiled_sample == compiled
        sim.configure(CupParameters.from_material(material, mass))
        sim.grasp(grasp)
        rows = []
        for k in range(400):
            sim.step(grasp, knock if 200 <= k < 205 else 0.0, pour_rate_kg_s=0.1 if k > 300 else 0.0)
            rows.append((sim.true_force_n, sim.normal_force_n, sim.slid_m, sim.drop_m, sim.max_pad_normal_force_n, sim.thumb_position_m))
        traces.append(np.array(rows))
    np.testing.assert_array_equal(traces[0], traces[1])
    assert traces[0][:, 2].max() > 0  # the knock made it slide: the comparison covers sliding
