"""``python -m eval.experiments.*`` run for real on tiny budgets (``--quick`` protocols, a few
trials), checked against what they compute."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINE_KEYS = [
    "cfg", "weight", "detected", "slipped", "median", "ns_cross", "ns_eq7", "ns_slipped", "rho", "dropped", "d1g",
    "dFg", "rep_slipped", "rep_detected", "rep_detected_by_f", "rep_d1g", "rep_dFg", "rep_undeclared", "ns_max_d1sq", "separability",
    "hits", "held_knocks", "decline_per_n", "rep_median_d1sq",
]  # fmt: skip


def run_module(*args: str, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


@pytest.fixture(scope="module")
def quick_lines():
    """calibrate on the quick protocols, the FSR tilted to 25 deg first, then the default hand."""
    from eval.experiments.calibrate import calibrate

    tilted = calibrate({"quick": True, "tilt": 25.0})
    return calibrate({"quick": True}), tilted


def test_a_configuration_becomes_parameter_objects():
    from eval.experiments.calibrate import overrides

    cfg = {
        "seed": 3, "taper": 4.0, "contact_s": {"metal": 0.003, "plastic": 0.006, "paper": 0.008}, "damping": 2.0,
        "kv": 3e-4, "materials": {"paper": {"taper_deg": 9.0, "striker_contact_s": 0.01, "rs_b_ratio": 0.05}},
        "knock_s": 0.201, "grasp_factor": 1.3, "hit": "axis",
    }  # fmt: skip
    o = overrides(cfg)
    assert o.seed == 3
    assert (o.hand.thumb_damping_scale, o.hand.kelvin_voigt_tau_s, o.hand.fsr_tilt_deg) == (2.0, 3e-4, 15.0)
    assert (o.protocol.impulse_time_s, o.protocol.knock_jitter_s, o.protocol.slip_grasp_factor) == (0.201, 0.002, 1.3)
    assert o.protocol.slip_striker_hit == "axis" and o.protocol.weight_striker_hit == "axis"
    # The taper key wins over a material's taper_deg; a material's striker_contact_s wins over contact_s.
    assert o.cup_overrides["paper"] == {"taper_deg": 4.0, "striker_contact_s": 0.01, "rs_b_ratio": 0.05}
    assert o.cup_overrides["metal"] == {"taper_deg": 4.0, "striker_contact_s": 0.003}
    # Absent: each cup's own everything, and the protocol's own knock and hit.
    assert overrides({}).cup_overrides == {m: {} for m in ("metal", "plastic", "paper")}
    assert overrides({}).protocol.slip_striker_hit == "rim_fingers"


def test_calibrate_writes_its_line_and_an_override_changes_the_numbers(quick_lines, tmp_path):
    default, tilted = quick_lines
    assert list(default) == LINE_KEYS and list(tilted) == LINE_KEYS
    assert default["cfg"] == {"quick": True} and tilted["cfg"] == {"quick": True, "tilt": 25.0}
    assert default["rep_slipped"] <= 18 and len(default["rep_median_d1sq"]) == 6  # --quick: 6 rows, 3 trials each
    assert default["held_knocks"]["trials"] == 27  # 3 objects x (2 knocks + load/unload) x 3 trials
    # A steeper FSR carries more of the wall friction: the readings, and so d1^2, change.
    assert tilted["rep_median_d1sq"] != default["rep_median_d1sq"]
    # The command, in a process of its own, prints and appends the line computed here after the tilted run:
    # the tilt was a parameter of that run only.
    out = tmp_path / "lines.jsonl"
    result = run_module("eval.experiments.calibrate", json.dumps({"quick": True}), str(out))
    assert result.returncode == 0, result.stderr
    lines = out.read_text().splitlines()
    assert lines == [result.stdout.strip()] and json.loads(lines[0]) == default


def test_calibrate_refuses_a_bad_configuration_in_one_line(capsys):
    from eval.experiments.calibrate import main

    bad = ('{"quik": true}', '{"tilt": 99}', '{"materials": {"paper": {"bogus": 1}}}', "{nope", '{"hit": "side"}',
           '{"materials": {"metal": {"rs_dc_m": 1.0}}}')  # fmt: skip
    for cfg in bad:
        assert main([cfg]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err


def test_independence_compares_seeds_and_the_shifted_knock(tmp_path):
    from eval.experiments.independence import compare, configs, parse_seeds

    assert parse_seeds("0-2") == [0, 1, 2] and parse_seeds("4,7") == [4, 7]
    with pytest.raises(ValueError, match="--seeds"):
        parse_seeds("a-b")
    assert configs([0, 1], False) == [{"seed": 0}, {"seed": 1}, {"seed": 0, "knock_s": 0.201}]
    lines = [
        {"cfg": {"seed": 0}, "slipped": 35, "rep_median_d1sq": {"a": 0.01, "b": 0.02}},
        {"cfg": {"seed": 1}, "slipped": 33, "rep_median_d1sq": {"a": 0.5, "b": 0.5}},
        {"cfg": {"seed": 0, "knock_s": 0.201}, "slipped": 34, "rep_median_d1sq": {"a": 0.015, "b": 0.01}},
    ]
    result = compare(lines, [0, 1])
    assert result["table_iii_rows_that_slip_spread"] == 2 and result["table_iii_rows_that_slip_by_seed"] == {0: 35, 1: 33}
    assert result["largest_row_median_d1sq_ratio"] == 2.0 and result["largest_ratio_row"] == "b"
    # For real, on the quick protocols: two seeds and the shifted knock.
    out = tmp_path / "ind"
    run = run_module("eval.experiments.independence", "--out", str(out), "--seeds", "0-1", "--quick")
    assert run.returncode == 0, run.stderr
    written = json.loads((out / "independence.json").read_text())
    assert written["seeds"] == [0, 1] and len((out / "seeds.jsonl").read_text().splitlines()) == 3
    assert written["largest_row_median_d1sq_ratio"] >= 1.0
    again = run_module("eval.experiments.independence", "--out", str(out), "--seeds", "0-1", "--quick")
    assert again.returncode == 2 and "exists" in again.stderr  # never appends to another run's lines


def test_knock_phases_prints_one_line_per_cup(capsys):
    from eval.experiments import knock_phases

    assert knock_phases.main(["metal", "0.22", "2.5", "1.0", "{}", "0.00275"]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    assert line.startswith("metal 0.22 kg, 2.5 x holding, 1 N, {}, contact 0.00275 s: slips ")
    slips = int(line.split("slips ")[1].split("/")[0])
    low, median, high = (float(v) for v in re.search(r"min (\S+) median (\S+) max (\S+)$", line).groups())
    assert 0 <= slips <= 8 and 0.0 < low <= median <= high


def test_results_hold_no_code_and_the_experiments_patch_nothing():
    assert not sorted((ROOT / "results").rglob("*.py"))
    for path in (ROOT / "eval" / "experiments").glob("*.py"):
        assert "sys.path" not in path.read_text(), path


def test_runner_reads_configurations_one_a_line(tmp_path, capsys):
    from eval.experiments.runner import main

    configs = tmp_path / "configs.jsonl"
    configs.write_text('{"tilt": 5.0}\n\n{"hit": "axis"}\n')
    assert main([str(configs), str(tmp_path / "out.jsonl"), "--dry-run", "--quick"]) == 0
    assert [json.loads(line) for line in capsys.readouterr().out.splitlines()] == [
        {"tilt": 5.0, "quick": True}, {"hit": "axis", "quick": True},
    ]  # fmt: skip
    configs.write_text('{"tilt": 5.0}\n{"hit": "middle"}\n')  # a bad one stops the command before any runs
    assert main([str(configs), str(tmp_path / "out.jsonl")]) == 2
    assert "bad configuration" in capsys.readouterr().err and not (tmp_path / "out.jsonl").exists()


def test_margin_oracle_drops_every_cup_below_the_holding_force(tmp_path):
    from eval.experiments import margin_oracle

    out = tmp_path / "oracle"
    assert margin_oracle.main(["--scenarios", "heldout", "--episodes", "2", "--margins", "0.5,1.5", "--out", str(out)]) == 0
    below, above = json.loads((out / "margin_oracle.json").read_text())["margins"]
    # Half the force that holds the cup's weight cannot hold it: it slides out of the grasp.
    assert below["margin"] == 0.5 and below["dropped"] == 1.0 and below["lost_wilson"][1] == 1.0
    assert above["mean_grip_force_n"] > below["mean_grip_force_n"]
    assert json.loads((out / "run.json").read_text())["status"] == "done"


def test_load_follow_at_gain_zero_is_the_zero_policy_and_a_gain_adds_grip(tmp_path):
    import gymnasium as gym
    import numpy as np

    import envs
    from eval.experiments import load_follow

    out = tmp_path / "follow"
    assert load_follow.main(["--scenarios", "heldout", "--episodes", "2", "--seed", "5", "--gains", "0,4", "--deadband-n", "0", "--out", str(out)]) == 0
    zero, strong = json.loads((out / "load_follow.json").read_text())["gains"]
    env = gym.make(envs.ENV_ID, scenario="heldout")
    grips, margins = [], []
    for seed in (5, 6):
        env.reset(seed=seed)
        grip, holding, done = [], [], False
        while not done:
            _, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
            grip.append(info["grip_force_n"])
            holding.append(info["holding_force_n"])
            done = terminated or truncated
        grips.append(np.mean(grip))
        margins.append(np.mean(np.asarray(grip) / np.asarray(holding)))
    assert zero["mean_grip_force_n"] == pytest.approx(np.mean(grips), rel=1e-12)
    assert zero["median_safety_margin"] == pytest.approx(np.median(margins), rel=1e-12)
    assert strong["mean_grip_force_n"] > zero["mean_grip_force_n"]


@pytest.mark.parametrize("args, match", [(["--gains", "1,-2"], "--gains"), (["--deadband-n", "-1"], "--deadband-n")])
def test_load_follow_refuses_bad_settings(tmp_path, capsys, args, match):
    from eval.experiments import load_follow

    assert load_follow.main([*args, "--out", str(tmp_path / "x")]) == 2
    assert match in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_load_ratio_at_its_default_scale_is_what_the_evaluator_measures(tmp_path):
    from agents.load_ratio import DEFAULT_USER_FORCE_SCALE
    from eval.evaluate import evaluate
    from eval.experiments import load_ratio

    out = tmp_path / "ratio"
    assert load_ratio.main(["--scenarios", "heldout", "--episodes", "3", "--seed", "5", "--scales", f"{DEFAULT_USER_FORCE_SCALE},1.5", "--out", str(out)]) == 0
    default, firm = json.loads((out / "load_ratio.json").read_text())["scales"]
    summary = evaluate(["load-ratio"], scenarios="heldout", episodes=3, seed=5, out=tmp_path / "eval", baseline="load-ratio", figures=False, trace_episodes=0).summaries["load-ratio"]
    assert default["mean_grip_force_n"] == pytest.approx(summary["mean_grip_force_n"], rel=1e-9)
    assert default["median_safety_margin"] == pytest.approx(summary["safety_margin_median"], rel=1e-9)
    assert default["lost"] == summary["lost"]
    assert firm["mean_grip_force_n"] > 1.5 * default["mean_grip_force_n"]  # 1.5 / 0.8 = 1.9 times the grip, less where the bound clips


def test_load_ratio_refuses_a_scale_of_zero(tmp_path, capsys):
    from eval.experiments import load_ratio

    assert load_ratio.main(["--scales", "1,0", "--out", str(tmp_path / "x")]) == 2
    assert "--scales" in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_cup_class_places_a_mass_against_train_range():
    from envs.scenarios import cup_class
    from eval.experiments.margin_classes import set_classes

    # train's metal cups weigh 0.20-0.85 kg, its paper cups 0.08-0.32 kg (envs.scenarios).
    assert [cup_class("metal", m) for m in (0.15, 0.20, 0.5, 0.85, 0.95)] == ["metal light", "metal train", "metal train", "metal train", "metal heavy"]
    assert cup_class("paper", 0.06) == "paper light" and cup_class("paper", 0.36) == "paper heavy"
    assert set_classes("train") == {"metal train", "paper train", "plastic train"}
    assert set_classes("heldout") == {f"{m} {c}" for m in ("metal", "paper", "plastic") for c in ("light", "heavy")}
    assert set_classes("stress") == set_classes("train")  # train's masses
    assert set_classes("paper") == {"metal train", "plastic train", "paper train"}  # Table I's masses all lie inside


def _rows(margin, lost, margins, grip=1.0):
    return [{"margin": margin, "lost": i < lost, "safety_margin": s, "grip_sum_n": grip, "steps": 1} for i, s in enumerate(margins)]


def test_class_oracle_takes_the_lowest_median_within_the_budget():
    from eval.experiments.margin_classes import best_class_margins

    # Class a (three cups) loses one at 1.2 and none at 2.0; class b (two cups) keeps both at 1.2.
    table = {
        "a": {1.2: _rows(1.2, 1, [1.2, 1.2, 1.2]), 2.0: _rows(2.0, 0, [2.0, 2.0, 2.0], grip=2.0)},
        "b": {1.2: _rows(1.2, 0, [1.3, 1.3]), 2.0: _rows(2.0, 0, [2.0, 2.0], grip=2.0)},
    }
    keep_all, lose_one = best_class_margins(table, [0, 1])
    # Budget 0: a at 2.0, margins 2, 2, 2, 1.3, 1.3, median 2.0.
    assert keep_all["margins"] == {"a": 2.0, "b": 1.2} and keep_all["lost"] == 0
    assert keep_all["median_safety_margin"] == 2.0 and keep_all["mean_grip_force_n"] == pytest.approx(8 / 5)
    # Budget 1: a at 1.2, margins 1.2, 1.2, 1.2, 1.3, 1.3, median 1.2.
    assert lose_one["margins"] == {"a": 1.2, "b": 1.2} and lose_one["lost"] == 1 and lose_one["median_safety_margin"] == 1.2
    # Where losing a cup buys no lower median, the one that keeps it is taken.
    table["a"][2.0] = _rows(2.0, 0, [1.2, 1.2, 1.2], grip=2.0)
    assert best_class_margins(table, [1])[0]["margins"] == {"a": 2.0, "b": 1.2}
    table["a"] = {1.2: _rows(1.2, 1, [1.2, 1.2, 1.2])}
    assert best_class_margins(table, [0, 1])[0] is None


def test_margin_classes_runs_the_oracle_per_class(tmp_path, capsys):
    import csv

    from eval.experiments import margin_classes

    out = tmp_path / "classes"
    # Bad values are refused in one line, before anything runs.
    assert margin_classes.main(["--episodes", "2", "--budgets", "1.5", "--out", str(out)]) == 2
    assert "--budgets must be comma-separated integers" in capsys.readouterr().err
    assert margin_classes.main(["--episodes", "2", "--margins", "1.5,1.50", "--out", str(out)]) == 2
    assert "--margins must be distinct" in capsys.readouterr().err
    many = ",".join(str(1 + i / 10) for i in range(12))  # 12 ** 6 choices for heldout's six classes
    assert margin_classes.main(["--episodes", "2", "--margins", many, "--out", str(out)]) == 2
    assert "give at most 11" in capsys.readouterr().err and not out.exists()

    assert margin_classes.main(["--scenarios", "heldout", "--episodes", "2", "--margins", "0.5,1.5", "--budgets", "0,2", "--out", str(out)]) == 0
    result = json.loads((out / "margin_classes.json").read_text())
    rows = list(csv.DictReader(open(out / "episodes.csv")))
    assert len(rows) == 4 and {r["margin"] for r in rows} == {"0.5", "1.5"}
    # Half the holding force drops every cup (as the margin oracle's test); the table counts them.
    assert all(r["lost"] == "True" for r in rows if r["margin"] == "0.5")
    assert sum(c["episodes"] for c in result["classes"]) == 2
    assert sum(b["lost"] for c in result["classes"] for b in c["by_margin"] if b["margin"] == 0.5) == 2
    kept = result["budgets"][0]
    assert kept["budget"] == 0 and set(kept["margins"].values()) == {1.5}
    lost_at_15 = sum(r["lost"] == "True" for r in rows if r["margin"] == "1.5")
    assert kept["lost"] == lost_at_15 == 0
