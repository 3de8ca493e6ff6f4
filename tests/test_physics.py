"""The simulated dynamics against the papers' physics: ringing frequency, holding, slip, d1^2.

Every number here comes out of MuJoCo and the pad interface; the tests only read
``envs.simulate_trial``'s streams, as a researcher would.
"""

import math

import numpy as np
import pytest
import pywt

from envs import CupParameters, simulate_trial
from envs.scenarios import PAPER_OBJECTS
from envs.validate import damped_sine_frequency_hz

FS_HZ = 1000.0
IMPULSE_TIME_S = 0.2
RING_START = int(IMPULSE_TIME_S * FS_HZ) + 8  # after the 5 ms contact


def predicted_frequency_hz(material: str, mass_kg: float) -> float:
    """sqrt(2 k_e / m_eff) / 2pi; the pads are massless, so m_eff is the cup's mass."""
    k_e = CupParameters.from_material(material, mass_kg).stiffness_n_per_m
    return math.sqrt(2 * k_e / mass_kg) / (2 * math.pi)


def fitted_frequency_hz(signal: np.ndarray) -> float:
    """Damped-sine fit of the ring (``features.estimate_mass``'s fit, tested on hand-made sines)."""
    return damped_sine_frequency_hz(signal)[0]


def ring_frequency_hz(material: str, mass_kg: float, grasp_force_n: float) -> float:
    # On the axis, as the weight paper's model of the ring has it (an off-axis hit adds rocking).
    record = simulate_trial(material, mass_kg, grasp_force_n, 2.0, duration_s=0.6, noise=False, striker_hit="axis")
    assert record.slip_onset_s is None, "the 2 N knock should not make this grasp slip"
    return fitted_frequency_hz(record.true_force_n[RING_START : RING_START + 300])


@pytest.mark.parametrize("material,group,mass_kg,forces", PAPER_OBJECTS, ids=[g for _, g, _, _ in PAPER_OBJECTS])
def test_ringing_frequency_matches_two_contact_model(material, group, mass_kg, forces):
    measured = ring_frequency_hz(material, mass_kg, max(forces))
    expected = predicted_frequency_hz(material, mass_kg)
    assert measured == pytest.approx(expected, rel=0.03), f"group {group}: {measured:.2f} Hz vs {expected:.2f} Hz"


@pytest.mark.parametrize("material,mass_kg", [("metal", 0.3), ("plastic", 0.25), ("paper", 0.15)])
def test_doubling_the_mass_lowers_the_frequency_by_sqrt2(material, mass_kg):
    cup = CupParameters.from_material(material, 2 * mass_kg)
    grasp = 3.0 * cup.holding_force_n()  # holds both masses with room for the knock
    ratio = ring_frequency_hz(material, mass_kg, grasp) / ring_frequency_hz(material, 2 * mass_kg, grasp)
    assert ratio == pytest.approx(math.sqrt(2), rel=0.03)


@pytest.mark.parametrize("material,group,mass_kg,forces", PAPER_OBJECTS, ids=[g for _, g, _, _ in PAPER_OBJECTS])
def test_table_one_objects_do_not_creep_at_their_grasp_forces(material, group, mass_kg, forces):
    for force in forces:
        record = simulate_trial(material, mass_kg, force, 0.0, duration_s=2.0, noise=False)
        creep_mm = abs(record.object_drop_m[-1] - record.object_drop_m[0]) * 1e3
        assert creep_mm < 0.1, f"group {group} at {force} N crept {creep_mm:.4f} mm"
        assert record.slip_onset_s is None and not record.dropped


def static_margin_n(material: str, mass_kg: float, grasp_force_n: float) -> float:
    """Extra downward load the grasp holds statically: capacity minus weight."""
    cup = CupParameters.from_material(material, mass_kg)
    weight_n = mass_kg * 9.81
    return weight_n * (grasp_force_n / cup.holding_force_n() - 1.0)


@pytest.mark.parametrize("material,mass_kg,grasp_force_n", [("metal", 0.62, 2.0), ("plastic", 0.235, 2.0), ("paper", 0.265, 1.5)])
def test_impulse_beyond_the_friction_margin_slips_and_within_it_does_not(material, mass_kg, grasp_force_n):
    margin = static_margin_n(material, mass_kg, grasp_force_n)
    assert 0 < 2 * margin <= 20, "pick a grasp whose doubled margin the striker can reach"
    beyond = simulate_trial(material, mass_kg, grasp_force_n, 2.0 * margin, duration_s=0.5)
    within = simulate_trial(material, mass_kg, grasp_force_n, 0.25 * margin, duration_s=0.5)
    assert beyond.slip_onset_s is not None and beyond.slip_onset_s >= IMPULSE_TIME_S
    assert within.slip_onset_s is None
    # The slip is in the ground truth streams too.
    assert beyond.object_drop_m.max() > within.object_drop_m.max()
    assert beyond.slip_velocity_m_s.min() < 0 <= within.slip_velocity_m_s.min() + 1e-12


def max_d1sq(fsr_n: np.ndarray) -> float:
    return float((pywt.dwt(fsr_n, "haar")[1] ** 2).max())


def test_load_unload_ramp_and_slip_are_told_apart_by_haar_energy(capsys):
    n = 2000
    ramp = np.concatenate([np.linspace(1.0, 5.0, n // 2), np.linspace(5.0, 1.0, n // 2)])  # 4 N/s up, then down
    ramp_d1 = {}
    for material, mass_kg in [("metal", 0.42), ("plastic", 0.235), ("paper", 0.105)]:
        record = simulate_trial(material, mass_kg, ramp, 0.0, duration_s=n / FS_HZ, seed=3)
        assert record.slip_onset_s is None
        ramp_d1[material] = max_d1sq(record.fsr_n)
    slip = simulate_trial("plastic", 0.235, 2.0, 6.0, duration_s=0.5, seed=3)
    assert slip.slip_onset_s is not None
    slip_d1 = max_d1sq(slip.fsr_n)
    with capsys.disabled():
        print(f"\nmax d1^2: load/unload ramps {ramp_d1}, impulse slip {slip_d1:.4f}")
    assert max(ramp_d1.values()) <= 0.002
    assert slip_d1 >= 0.01


def test_a_slip_on_the_straight_wall_leaves_the_squeeze_unchanged():
    # An axial knock on a straight wall: the cup slides along the wall, so only the friction
    # term of the reading can fall (an off-axis hit also turns the cup: see the next test).
    from envs.disturbances import Impulse
    from envs.hand_model import HandSimulator

    sim = HandSimulator()
    cup = CupParameters.from_material("metal", 0.42, taper_deg=0.0)
    grasp_n = 1.12 * cup.holding_force_n()
    sim.configure(cup)
    sim.set_striker_hit("axis")
    sim.grasp(grasp_n)
    knock = Impulse(0.05, 4.0)
    squeeze, slid = [], 0.0
    for k in range(200):
        sim.step(grasp_n, knock.force_n(k * 1e-3 + 5e-4))
        squeeze.append(sim.grip_force_n)
        slid += sim.slid_m
    assert slid > 50e-6, "the knock must slip the cup for this test to mean anything"
    assert np.ptp(squeeze) < 1e-6 * grasp_n


def test_a_rim_hit_changes_the_squeeze_with_the_knock():
    # Down on the rim, the knock's moment turns the cup in the grasp: the squeeze swings, by
    # more for a harder knock, though the wall is straight.
    from envs.disturbances import Impulse
    from envs.hand_model import HandSimulator

    sim = HandSimulator()
    cup = CupParameters.from_material("metal", 0.42, taper_deg=0.0)
    grasp_n = 3.0 * cup.holding_force_n()
    sim.configure(cup)
    swings = []
    for peak_n in (1.0, 2.0, 4.0):
        sim.grasp(grasp_n)
        knock = Impulse(0.05, peak_n)
        squeeze = []
        for k in range(100):
            sim.step(grasp_n, knock.force_n(k * 1e-3 + 5e-4))
            squeeze.append(sim.grip_force_n)
        swings.append(np.ptp(squeeze))
    assert swings[0] > 1e-4 * grasp_n and swings[0] < swings[1] < swings[2]
