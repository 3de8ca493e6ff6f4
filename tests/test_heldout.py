"""The heldout scenario set really holds out: no mass or stiffness it draws is one train can draw."""

from pathlib import Path

import numpy as np
import pytest

from envs.scenarios import PAPER_OBJECTS, SCENARIO_SETS, read_paper_objects


def _inside(value, intervals):
    return any(low <= value <= high for low, high in intervals)


def test_heldout_masses_and_stiffness_scales_lie_outside_train():
    train, heldout = SCENARIO_SETS["train"], SCENARIO_SETS["heldout"]
    rng = np.random.default_rng(0)
    for _ in range(300):
        scenario = heldout.sample(rng)
        cup = scenario.cup
        assert not _inside(cup.mass_kg, train.mass_kg[cup.material])
    for material, intervals in heldout.mass_kg.items():
        assert _disjoint(intervals, train.mass_kg[material]), material
    assert _disjoint(heldout.stiffness_scale, train.stiffness_scale)


def _disjoint(a, b):
    return all(high_a < low_b or high_b < low_a for low_a, high_a in a for low_b, high_b in b)


TABLE_ONE = Path(__file__).resolve().parents[1].parent / "shared" / "papers" / "tables" / "weight_experiments.csv"


@pytest.mark.skipif(not TABLE_ONE.exists(), reason="../shared/papers is not beside this checkout")
def test_paper_objects_equal_the_papers_table_one():
    assert read_paper_objects(TABLE_ONE) == PAPER_OBJECTS


def test_paper_set_draws_table_one_objects_and_forces():
    rng = np.random.default_rng(0)
    objects = {(m, mass): forces for m, _, mass, forces in PAPER_OBJECTS}
    for _ in range(50):
        s = SCENARIO_SETS["paper"].sample(rng)
        assert s.desired_force_n in objects[(s.cup.material, s.cup.mass_kg)]


def test_stress_set_draws_slippery_soft_cups_and_harder_disturbances():
    import gymnasium as gym

    from envs import ENV_ID
    from envs.cups import MATERIALS

    stress, train = SCENARIO_SETS["stress"], SCENARIO_SETS["train"]
    rng = np.random.default_rng(0)
    for _ in range(200):
        cup = stress.sample(rng).cup
        base = MATERIALS[cup.material]
        assert 0.55 <= cup.static_friction / base.static_friction <= 0.85
        assert 0.5 <= cup.stiffness_n_per_m / base.stiffness_n_per_m <= 0.7
    assert stress.impulse_rate_hz == 2 * train.impulse_rate_hz and stress.impulse_force_range_n[1] > train.impulse_force_range_n[1]
    env = gym.make(ENV_ID, scenario="stress").unwrapped
    assert (env.impulse_rate_hz, env.impulse_force_range_n, env.pour_rate_range_kg_s) == (3.0, (4.0, 18.0), (0.5, 1.0))
    # A disturbance kwarg given to the env wins over the set's.
    assert gym.make(ENV_ID, scenario="stress", impulse_rate_hz=0.5).unwrapped.impulse_rate_hz == 0.5
    assert gym.make(ENV_ID).unwrapped.impulse_rate_hz == train.impulse_rate_hz == 1.5
