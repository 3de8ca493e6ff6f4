"""The scripted-trial API's stable names, and the demo CLI run for real."""

import math
import subprocess
import sys

import numpy as np
import pytest

from envs import simulate_trial

RECORD_ARRAYS = ("time_s", "fsr_n", "true_force_n", "slip_velocity_m_s", "object_drop_m")


def test_trial_record_has_the_stable_fields():
    record = simulate_trial("paper", 0.105, 1.0, 1.0, duration_s=0.3, seed=5)
    for name in RECORD_ARRAYS:
        assert getattr(record, name).shape == (300,)
    assert record.time_s[0] == pytest.approx(0.001) and record.time_s[-1] == pytest.approx(0.3)
    assert record.impulse_time_s == pytest.approx(0.2)
    assert record.params["material"] == "paper" and record.params["seed"] == 5
    # The FSR reads the true force to within noise before the knock.
    before = slice(0, 200)
    assert np.abs(record.fsr_n[before] - record.true_force_n[before]).mean() < 0.01


def test_trial_is_reproducible_and_seed_changes_only_the_noise():
    a = simulate_trial("metal", 0.42, 4.0, 2.0, duration_s=0.3, seed=1)
    b = simulate_trial("metal", 0.42, 4.0, 2.0, duration_s=0.3, seed=1)
    c = simulate_trial("metal", 0.42, 4.0, 2.0, duration_s=0.3, seed=2)
    np.testing.assert_array_equal(a.fsr_n, b.fsr_n)
    np.testing.assert_array_equal(a.true_force_n, c.true_force_n)
    assert not np.array_equal(a.fsr_n, c.fsr_n)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"impulse_n": 30.0}, "impulse_n"),
        ({"grasp_force_n": -2.0}, "grasp_force_n"),
        ({"grasp_force_n": np.ones(10)}, "grasp_force_n"),
        ({"duration_s": 0.0}, "duration_s"),
        ({"mass_kg": 0.0}, "mass_kg"),
        ({"material": "glass"}, "material"),
        ({"striker_hit": "side"}, "striker_hit"),
    ],
)
def test_bad_trial_arguments_name_the_parameter(kwargs, name):
    args = {"material": "plastic", "mass_kg": 0.2, "grasp_force_n": 2.0, "impulse_n": 1.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        simulate_trial(
            args.pop("material"), args.pop("mass_kg"), args.pop("grasp_force_n"), args.pop("impulse_n"), duration_s=args.pop("duration_s", 0.3), **args
        )


def run_demo(*args):
    return subprocess.run([sys.executable, "-m", "envs.demo", *args], capture_output=True, text=True, timeout=300)


def test_demo_cli_writes_summary_trace_and_plot(tmp_path):
    out = tmp_path / "demo"
    result = run_demo("--duration-s", "0.5", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "ringing_peak_hz" in result.stdout and "slip_onset_s" in result.stdout
    for name in ("trace.csv", "trace.png", "summary.json"):
        assert (out / name).stat().st_size > 0
    header = (out / "trace.csv").read_text().splitlines()[0]
    assert header.startswith("time_s,fsr_n,true_force_n")
    import csv
    import json
    import math

    summary = json.loads((out / "summary.json").read_text())
    with (out / "trace.csv").open() as fh:
        trace = {k: np.array([float(v) for v in col]) for k, col in zip(header.split(","), zip(*list(csv.reader(fh))[1:]))}
    assert len(trace["time_s"]) == 500 and trace["time_s"][-1] == pytest.approx(0.5)
    # The defaults, echoed.
    assert (summary["material"], summary["mass_kg"], summary["grasp_force_n"], summary["impulse_n"]) == ("plastic", 0.235, 2.0, 4.0)
    # The ring of 0.235 kg on two plastic contacts (k_e = 38343 N/m, weight paper Table I):
    # f = sqrt(2 k_e / m) / (2 pi) = 90.92 Hz; the knock's ringing peaks there.
    predicted = math.sqrt(2 * 38343.0 / 0.235) / (2 * math.pi)
    assert summary["predicted_frequency_hz"] == pytest.approx(predicted, abs=0.006)
    assert summary["ringing_peak_hz"] == pytest.approx(predicted, rel=0.03)
    # The least holding force, m g (cos a - mu sin a) / (2 (sin a + mu cos a)), mu = 1.5, a = 6 deg.
    a, mu = math.radians(6.0), 1.5
    assert summary["holding_force_n"] == pytest.approx(0.235 * 9.81 * (math.cos(a) - mu * math.sin(a)) / (2 * (math.sin(a) + mu * math.cos(a))), abs=6e-5)
    # Numbers the trace itself gives: the FSR over the 50 ms before the knock at 0.2 s (the
    # samples ending in (0.15, 0.2] s: a sample is stamped at its end), the largest level-1
    # Haar energy (x[2k+1] - x[2k])^2 / 2, the cup's drop at the end.
    fsr = trace["fsr_n"]
    before = (trace["time_s"] > 0.15 + 1e-9) & (trace["time_s"] < 0.2 + 1e-9)
    assert before.sum() == 50
    assert summary["fsr_before_impulse_n"] == pytest.approx(fsr[before].mean(), abs=6e-5)
    max_d1sq = float((((fsr[1::2] - fsr[0::2]) ** 2) / 2).max())
    assert summary["max_d1sq"] == pytest.approx(max_d1sq, rel=1e-5)
    assert summary["d1sq_above_threshold"] is (max_d1sq > 0.01)
    assert summary["final_drop_mm"] == pytest.approx(trace["object_drop_m"][-1] * 1e3, abs=6e-5)
    # A 4 N knock on a 2 N grasp (3.3 x the holding force) does not slip the cup.
    # The default knock (4 N on the rim, at 0.2 s) slides the cup at once: its onset lies within the hit.
    assert summary["striker_hit"] == "rim_fingers" and 0.2 <= summary["slip_onset_s"] <= 0.2055
    assert summary["dropped"] is False and summary["crushed"] is False  # JSON booleans, not "False"


@pytest.mark.parametrize(
    "args,message",
    [
        (["--mass-kg", "-1"], "error: --mass-kg must be in [0.02, 2.0] kg"),
        (["--grasp-force-n", "0"], "error: --grasp-force-n must be in [0.05, 30.0] N"),
        (["--duration-s", "100"], "error: --duration-s must be in [0.016, 60.0] s"),
        (["--seed", "-1"], "error: --seed must be >= 0"),
    ],
)
def test_demo_cli_bad_input_is_one_line_naming_the_flag(tmp_path, args, message):
    result = run_demo(*args, "--out", str(tmp_path / "x"))
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and result.stderr.startswith(message), result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "x").exists()


def test_demo_cli_help():
    result = run_demo("--help")
    assert result.returncode == 0 and "--impulse-n" in result.stdout


def test_the_striker_contact_time_is_the_materials_unless_given():
    from envs.cups import MATERIALS

    for material in ("metal", "plastic", "paper"):
        record = simulate_trial(material, 0.3, 2.0, 1.0, duration_s=0.05, impulse_time_s=0.01, noise=False)
        assert record.params["impulse_duration_s"] == MATERIALS[material].striker_contact_s
    assert simulate_trial("paper", 0.3, 2.0, 1.0, duration_s=0.05, impulse_time_s=0.01, cup_overrides={"striker_contact_s": 0.004}).params["impulse_duration_s"] == 0.004
    assert simulate_trial("paper", 0.3, 2.0, 1.0, duration_s=0.05, impulse_time_s=0.01, impulse_duration_s=0.003).params["impulse_duration_s"] == 0.003
    with pytest.raises(ValueError, match="striker_contact_s"):
        simulate_trial("paper", 0.3, 2.0, 1.0, duration_s=0.05, cup_overrides={"striker_contact_s": 0.5})


def test_a_longer_hit_at_the_same_peak_rings_a_slow_cup_harder():
    # The 0.265 kg paper cup rings at 43 Hz, slow against these hits, so the hit's spectrum
    # there, (2FT/pi)|cos(pi f T)/(1 - (2fT)^2)|, grows with T: 0.52, 1, 1.42 for 2.5, 5, 7.5 ms
    # (measured on the true force: 0.47, 1, 1.42).  A 2 N knock at 2.5 N does not slip it.
    rings = []
    for contact_s in (0.0025, 0.005, 0.0075):
        record = simulate_trial("paper", 0.265, 2.5, 2.0, duration_s=0.4, noise=False, impulse_duration_s=contact_s)
        assert record.slip_onset_s is None
        rings.append(np.ptp(record.true_force_n[230:330]))
    assert rings[0] < 0.6 * rings[1] and 1.3 * rings[1] < rings[2]


def test_contact_age_follows_the_aging_law_exactly():
    from envs.interface import contact_age_after

    # Stuck: the contact ages with the clock.
    assert contact_age_after(0.15, 0.0, 2e-4, 1e-5) == pytest.approx(0.1502, rel=1e-12)
    # Sliding at 10 mm/s over D_c = 10 um: theta relaxes from 0.15 s towards D_c/v = 1 ms,
    # 1e-3 + 0.149 * exp(-0.2) after one 0.2 ms step (worked by hand: 0.1229908822).
    assert contact_age_after(0.15, 0.01, 2e-4, 1e-5) == pytest.approx(0.1229908822, rel=1e-9)
    # ... which a fine Euler integration of d(theta)/dt = 1 - v*theta/D_c approaches.
    theta, n = 0.15, 200_000
    for _ in range(n):
        theta += (2e-4 / n) * (1.0 - 0.01 * theta / 1e-5)
    assert contact_age_after(0.15, 0.01, 2e-4, 1e-5) == pytest.approx(theta, rel=1e-5)


def test_static_friction_at_the_settled_hold_is_the_materials():
    from envs.cups import SETTLED_HOLD_S, CupParameters

    cup = CupParameters.from_material("plastic", 0.235)
    mu_rest = cup.mu0 * (1 + cup.rs_b_ratio * math.log1p(SETTLED_HOLD_S * cup.rs_v0_m_s / cup.rs_dc_m))
    assert mu_rest == pytest.approx(cup.static_friction, rel=1e-12) and cup.mu0 < cup.static_friction
    from envs.trial import shared_simulator
    from envs import layout

    sim = shared_simulator()
    sim.configure(cup)
    sim.grasp(2.0)
    # Every pad stuck through the hand-over and settling: its contact is as old as the grasp.
    assert sim.pad_state[:, layout.STATE_CONTACT_AGE_S] == pytest.approx(SETTLED_HOLD_S, abs=2e-4)


def test_the_wall_roughness_acts_only_where_the_cup_slides():
    # Noise off: two seeds differ only in the wall's roughness.  The held grasp reads the same
    # load (a stuck pad's friction is set by equilibrium), the slipping knock does not.
    from envs.cups import CupParameters

    grasp = 1.12 * CupParameters.from_material("paper", 0.265).holding_force_n()
    a = simulate_trial("paper", 0.265, grasp, 3.0, duration_s=0.4, noise=False, seed=0)
    b = simulate_trial("paper", 0.265, grasp, 3.0, duration_s=0.4, noise=False, seed=1)
    assert a.slip_onset_s is not None and b.slip_onset_s is not None
    np.testing.assert_array_equal(a.true_force_n[:190], b.true_force_n[:190])
    assert not np.array_equal(a.true_force_n[200:], b.true_force_n[200:])


def test_an_off_axis_hit_turns_the_cup_and_an_axial_one_does_not():
    from envs.trial import shared_simulator

    turns = {}
    for hit in ("axis", "rim_fingers", "rim_thumb"):
        simulate_trial("metal", 0.42, 3.0, 4.0, duration_s=0.202, noise=False, striker_hit=hit, impulse_time_s=0.2)
        sim = shared_simulator()
        w = sim.data.qpos[sim._cup_qpos + 3 : sim._cup_qpos + 7]
        turns[hit] = 2.0 * math.atan2(w[2], w[0])  # rotation about the y axis (rad), quaternion (w, x, y, z)
    assert abs(turns["axis"]) < 0.01 * min(abs(turns["rim_fingers"]), abs(turns["rim_thumb"]))
    # Down on the fingers' side (+x) turns the cup about +y, on the thumb's side about -y.
    assert turns["rim_fingers"] > 1e-5 and turns["rim_thumb"] < -1e-5


def test_validate_refuses_an_out_it_cannot_create_before_running_its_checks(tmp_path):
    occupied = tmp_path / "a_file"
    occupied.write_text("keep me")
    result = subprocess.run([sys.executable, "-m", "envs.validate", "--out", str(occupied)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and f"cannot create --out {occupied}" in result.stderr and "Traceback" not in result.stderr
    assert result.stdout == "" and occupied.read_text() == "keep me"  # no check ran
