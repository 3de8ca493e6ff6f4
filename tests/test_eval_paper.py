"""``python -m eval.paper --quick`` run for real: the files, the printed rows beside, and determinism."""

import csv
import json
import subprocess
import sys

import pytest

WEIGHT_COLUMNS = [
    "method", "material", "group", "true_mass_kg", "mean_estimate_kg", "variance", "abs_error_kg", "rel_error_pct",
    "paper_mean_estimate_kg", "paper_rel_error_pct",
]  # fmt: skip
SLIP_COLUMNS = ["material", "mass_kg", "disturbing_force_n", "d1sq_max", "delta_f_n", "detection_ms", "paper_d1sq_max", "paper_delta_f_n", "paper_detection_ms"]


def run(out):
    return subprocess.run([sys.executable, "-m", "eval.paper", "--quick", "--out", str(out)], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    a, b = tmp_path_factory.mktemp("a"), tmp_path_factory.mktemp("b")
    results = run(a), run(b)
    for r in results:
        assert r.returncode == 0, r.stderr
    return a, b, results[0]


def test_writes_report_tables_and_figures(two_runs):
    out, _, result = two_runs
    for name in ("report.md", "weight_table.csv", "weight_trials.csv", "slip_table.csv", "slip_trials.csv", "slip_fit.json", "run.json", "fig11_decline.png", "weight_metal.png"):
        assert (out / name).stat().st_size > 0, name
    with (out / "weight_table.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == WEIGHT_COLUMNS
    assert {r["method"] for r in rows} == {"paper", "interpolated", "fit"} and len(rows) == 27
    # Paper values beside: group a prints 0.426 kg and delta = 0.006/0.420.
    a = next(r for r in rows if r["group"] == "a")
    assert float(a["paper_mean_estimate_kg"]) == 0.426 and float(a["paper_rel_error_pct"]) == pytest.approx(100 * 0.006 / 0.42)
    with (out / "slip_table.csv").open() as fh:
        slip = list(csv.DictReader(fh))
    assert list(slip[0]) == SLIP_COLUMNS
    assert "wrote" in result.stdout


def test_report_states_versions_and_seeds(two_runs):
    report = (two_runs[0] / "report.md").read_text()
    assert "seed 0" in report and "mujoco" in report and "numpy" in report
    assert "Where the simulation departs from the rig" in report


def test_same_seed_gives_an_identical_report(two_runs):
    a, b, _ = two_runs
    for name in ("report.md", "weight_table.csv", "weight_trials.csv", "slip_table.csv", "slip_trials.csv", "slip_fit.json"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_friction_only_bound_is_sin_tilt_times_half_the_weight(two_runs):
    from eval.paper import friction_decline_bound_n

    # sin 15 deg x 0.42 kg x 9.81 / 2, by hand: 0.25882 x 2.0601 = 0.53320 N.
    assert friction_decline_bound_n(0.42) == pytest.approx(0.53320, abs=1e-5)
    summary = json.loads((two_runs[0] / "run.json").read_text())["summary"]["decline_over_friction_bound"]
    # Table III's largest ratio: the 0.105 kg paper cup at 4 N, 1.3270 N against 0.25882 x 0.105 x 9.81 / 2 = 0.13330 N;
    # 25 of its 36 rows lie above the bound (counted row by row against the printed table).
    assert summary["paper"][1] == pytest.approx(1.3270 / 0.13330, abs=2e-3)
    assert summary["paper_rows_above"] == 25
    # The simulated side counts the slip table's rows with a decline, row by row against the bound.
    from eval.paper import friction_decline_bound_n as bound

    rows = [r for r in csv.DictReader((two_runs[0] / "slip_table.csv").open()) if r["delta_f_n"]]
    assert summary["simulated_rows"] == len(rows)
    assert summary["simulated_rows_above"] == sum(float(r["delta_f_n"]) > bound(float(r["mass_kg"])) for r in rows)
    assert "friction-only bound" in (two_runs[0] / "report.md").read_text()


def test_eq7_is_zero_where_the_papers_criterion_turns(two_runs):
    from eval.paper import eq7_zero_d1sq
    from features import predict_grip_decline

    # exp(-1.9181 / 0.3739) = exp(-5.12998) = exp(-5) x exp(-0.12998) = 0.0067379 x 0.87811 = 0.0059167, by hand.
    assert eq7_zero_d1sq() == pytest.approx(0.0059167, abs=5e-7)
    assert predict_grip_decline(eq7_zero_d1sq()) == pytest.approx(0.0, abs=1e-12)
    summary = json.loads((two_runs[0] / "run.json").read_text())["summary"]
    trials = [r for r in csv.DictReader((two_runs[0] / "slip_trials.csv").open()) if r["set"] == "no_slip"]
    assert summary["no_slip_trials_with_eq7_above_zero"] == sum(float(r["d1sq_max"]) > 0.0059167 for r in trials)


def test_the_tables_shape_by_disturbing_force_is_read_off_the_slip_table(two_runs):
    by_force = json.loads((two_runs[0] / "run.json").read_text())["summary"]["table_iii_by_disturbing_force"]
    rows = list(csv.DictReader((two_runs[0] / "slip_table.csv").open()))
    assert set(by_force) == {f"{float(r['disturbing_force_n']):g} N" for r in rows}
    for key, v in by_force.items():
        at = [r for r in rows if f"{float(r['disturbing_force_n']):g} N" == key]
        declines = [float(r["delta_f_n"]) for r in at if r["delta_f_n"]]
        assert v["simulated_mean_delta_f_n"] == pytest.approx(sum(declines) / len(declines), abs=1e-4)
        assert v["paper_mean_delta_f_n"] == pytest.approx(sum(float(r["paper_delta_f_n"]) for r in at) / len(at), abs=1e-4)
        d1 = sorted(float(r["d1sq_max"]) for r in at)
        assert v["simulated_median_d1sq_max"] == pytest.approx((d1[(len(d1) - 1) // 2] + d1[len(d1) // 2]) / 2, abs=1e-4)


def test_each_trial_draws_its_knock_time_from_its_seed():
    from eval.paper import PaperProtocol, knock_time_s

    IMPULSE_TIME_S, KNOCK_JITTER_S = PaperProtocol().impulse_time_s, PaperProtocol().knock_jitter_s
    times = [knock_time_s(seed) for seed in range(400)]
    assert times == [knock_time_s(seed) for seed in range(400)]
    assert all(IMPULSE_TIME_S <= t < IMPULSE_TIME_S + KNOCK_JITTER_S for t in times)
    # Both of the Haar transform's pairings, and offsets all over the sample.
    samples = [int(t * 1000) for t in times]
    assert {s % 2 for s in samples} == {0, 1}
    offsets = [t * 1000 - int(t * 1000) for t in times]
    assert min(offsets) < 0.1 and max(offsets) > 0.9


def test_the_protocol_and_the_hand_are_parameter_objects():
    import dataclasses

    from envs.hand_model import HandParameters
    from eval.paper import PaperProtocol, friction_decline_bound_n, knock_time_s
    from eval.paper.report import run_info

    with pytest.raises(dataclasses.FrozenInstanceError):
        PaperProtocol().impulse_time_s = 0.3
    fixed = PaperProtocol(impulse_time_s=0.201, knock_jitter_s=0.0)
    assert knock_time_s(7, fixed) == 0.201 and knock_time_s(7) != 0.201
    quick = PaperProtocol.quick_subset()
    assert quick.repeats_run == 2 and len(quick.slip_objects_run) == 3 and quick.slip_disturbances_run_n == (1.0, 4.0)
    assert quick.weight_disturbances_run_n == (2.0,) and quick.weight_grasp_forces_n((1.0, 2.0, 3.0, 4.0)) == (4.0,)
    # sin 25 deg x 0.42 kg x 9.81 / 2, by hand: 0.42262 x 2.0601 = 0.87064 N; the default hand's 15 deg gives 0.53320 N.
    assert friction_decline_bound_n(0.42, HandParameters(fsr_tilt_deg=25.0)) == pytest.approx(0.87064, abs=1e-5)
    assert friction_decline_bound_n(0.42, HandParameters()) == friction_decline_bound_n(0.42)
    # A protocol other than the default is recorded in run.json, field by field; the default and --quick are not.
    assert run_info(0, [], fixed)["protocol"] == {"impulse_time_s": 0.201, "knock_jitter_s": 0.0}
    assert "protocol" not in run_info(0, [], PaperProtocol()) and "protocol" not in run_info(0, [], quick)
    # Where the striker comes down: on the axis for the weight paper, on the rim for the slip paper.
    assert (PaperProtocol().weight_striker_hit, PaperProtocol().slip_striker_hit) == ("axis", "rim_fingers")


def test_the_repeated_table_is_read_off_the_slip_trials(two_runs):
    import statistics

    repeated = json.loads((two_runs[0] / "run.json").read_text())["summary"]["table_iii_repeated"]
    rows = [r for r in csv.DictReader((two_runs[0] / "slip_trials.csv").open()) if r["set"] in ("table_iii", "table_iii_repeat")]
    assert repeated["trials"] == len(rows) and repeated["trials_per_row"] == 3  # --quick: two repeats per row
    assert repeated["slips_detected"] == sum(r["slipped"] == "True" and r["detected"] == "True" for r in rows)
    assert len({r["knock_s"] for r in rows}) == len(rows)  # each trial its own knock time
    for key, v in repeated["by_object"].items():
        material, mass = key.split()
        at = sorted({float(r["disturbing_force_n"]) for r in rows if r["material"] == material and float(r["mass_kg"]) == float(mass)})
        for d, median in zip(at, v["median_d1sq_max"]):
            values = [
                float(r["d1sq_max"]) for r in rows
                if r["material"] == material and float(r["mass_kg"]) == float(mass) and float(r["disturbing_force_n"]) == d and r["slipped"] == "True"
            ]  # fmt: skip
            assert len(values) == 3 and median == pytest.approx(statistics.median(values), abs=1e-4)


def test_the_best_threshold_is_counted_by_hand():
    from eval.paper import best_threshold

    # Thresholds 0, 0.001, 0.003, 0.008, 0.012, 0.02, 0.05 misclassify 3, 2, 1, 2, 1, 2, 3
    # (slips at or below, holds above); the lowest of the tied is taken.
    assert best_threshold([0.02, 0.008, 0.05], [0.001, 0.012, 0.003]) == {"threshold": 0.003, "errors": 1}
    assert best_threshold([0.02, 0.05], [0.001, 0.012]) == {"threshold": 0.012, "errors": 0}


def test_separability_and_striker_hits_are_read_off_the_slip_trials(two_runs):
    summary = json.loads((two_runs[0] / "run.json").read_text())["summary"]
    rows = list(csv.DictReader((two_runs[0] / "slip_trials.csv").open()))
    slips = [float(r["d1sq_max"]) for r in rows if r["set"] in ("table_iii", "table_iii_repeat") and r["slipped"] == "True"]
    holds = [float(r["d1sq_max"]) for r in rows if r["set"] in ("no_slip", "no_slip_repeat") and r["slipped"] == "False"]
    sep = summary["slip_separability"]
    assert (sep["slips"], sep["holds"]) == (len(slips), len(holds))
    assert sep["lowest_slip_d1sq_max"] == pytest.approx(min(slips), rel=1e-6) and sep["highest_hold_d1sq_max"] == pytest.approx(max(holds), rel=1e-6)
    assert sep["holds_above_threshold"] == sum(v > 0.01 for v in holds) and sep["separable"] == (min(slips) > max(holds))
    no_slip = [r for r in rows if r["set"] in ("no_slip", "no_slip_repeat")]
    assert len({r["seed"] for r in no_slip}) == len(no_slip) == 27  # --quick: 9 no-slip trials, 2 repeats each
    held = summary["held_knocks"]
    held_d1 = [float(r["d1sq_max"]) for r in no_slip if r["slipped"] == "False"]
    assert held["trials"] == 27 and held["held"] == len(held_d1) and held["held_crossing_threshold"] == sum(v > 0.01 for v in held_d1)
    assert held["largest_held_d1sq_max"] == pytest.approx(max(held_d1), abs=1e-5)
    ramps = [float(r["d1sq_max"]) for r in no_slip if r["kind"] == "load/unload"]
    assert held["largest_load_unload_d1sq_max"] == pytest.approx(max(ramps), abs=1e-5)
    hit_rows = [r for r in rows if r["set"] == "table_iii_hit"]
    table = {r["seed"]: r for r in rows if r["set"] == "table_iii"}
    assert {r["striker_hit"] for r in table.values()} == {"rim_fingers"}
    for name in ("axis", "rim_thumb", "rim_fingers"):
        at = [r for r in hit_rows if r["kind"] == f"hit {name}"]
        assert len(at) == len(table) and all(r["seed"] in table and r["knock_s"] == table[r["seed"]]["knock_s"] for r in at)
        assert {r["striker_hit"] for r in at} == {name}
        assert summary["striker_hits"][name]["slipped"] == sum(r["slipped"] == "True" for r in at)
    # The table hits the rim on the fingers' side, so its rerun there is the table's own trial, not simulated again.
    rerun = {r["seed"]: r for r in hit_rows if r["kind"] == "hit rim_fingers"}
    assert all(rerun[seed]["d1sq_max"] == row["d1sq_max"] and rerun[seed]["slipped"] == row["slipped"] for seed, row in table.items())
    # The weight paper's knocks come down on the axis.
    weight = list(csv.DictReader((two_runs[0] / "weight_trials.csv").open()))
    assert {r["striker_hit"] for r in weight} == {"axis"}


def test_a_report_of_the_v0_physics_is_another_run(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    (out / "run.json").write_text(json.dumps({"command": "python -m eval.paper --out x", "seed": 0, "quick": True, "placement": "0"}))
    result = subprocess.run([sys.executable, "-m", "eval.paper", "--quick", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "holds another run" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_an_out_folder_holding_another_run_is_refused_and_kept(two_runs):
    a, _, _ = two_runs
    before = {p.name: p.read_bytes() for p in a.iterdir() if p.is_file()}
    other = subprocess.run([sys.executable, "-m", "eval.paper", "--quick", "--seed", "1", "--out", str(a)], capture_output=True, text=True, timeout=120)
    assert other.returncode == 2 and "Traceback" not in other.stderr and len(other.stderr.strip().splitlines()) == 1
    assert f"--out {a} holds another run" in other.stderr and "seed" in other.stderr
    assert {p.name: p.read_bytes() for p in a.iterdir() if p.is_file()} == before
    # The same command again reruns into it: the way a committed report is regenerated.
    again = run(a)
    assert again.returncode == 0, again.stderr
    assert (a / "slip_table.csv").read_bytes() == before["slip_table.csv"]
