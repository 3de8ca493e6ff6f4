"""``python -m eval.experiments.*`` run for real on tiny budgets (``--quick`` protocols, one or two
sets, a few trials), checked against what they compute and against the committed data in
``results/`` where a small run can reproduce it."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEARCH = ROOT / "results" / "calibration_search"
PLACEMENT = ROOT / "results" / "placement_check"
LINE_KEYS = [
    "cfg", "weight", "detected", "slipped", "median", "ns_cross", "ns_eq7", "ns_slipped", "rho", "dropped", "d1g",
    "dFg", "rep_slipped", "rep_detected", "rep_d1g", "rep_dFg", "rep_undeclared", "ns_max_d1sq", "separability",
    "placements",
]  # fmt: skip


def run_module(*args: str, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def cfgs_of(path: Path) -> list[str]:
    return sorted(json.dumps(json.loads(line)["cfg"], sort_keys=True) for line in path.read_text().splitlines())


def printed_cfgs(text: str) -> list[str]:
    return sorted(json.dumps(json.loads(line), sort_keys=True) for line in text.splitlines())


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
        "kv": 3e-4, "materials": {"paper": {"taper_deg": 9.0, "striker_contact_s": 0.01, "friction_ripple": 0.5}},
        "knock_s": 0.201, "grasp_factor": 1.3, "texture_phase": "drawn",
    }  # fmt: skip
    o = overrides(cfg)
    assert o.seed == 3 and o.placement == "drawn"
    assert (o.hand.thumb_damping_scale, o.hand.kelvin_voigt_tau_s, o.hand.fsr_tilt_deg) == (2.0, 3e-4, 15.0)
    # knock_jitter_s absent: a fixed knock, as the lines from before the draw ran.
    assert (o.protocol.impulse_time_s, o.protocol.knock_jitter_s, o.protocol.slip_grasp_factor) == (0.201, 0.0, 1.3)
    # The taper key wins over a material's taper_deg; a material's striker_contact_s wins over contact_s.
    assert o.cup_overrides["paper"] == {"taper_deg": 4.0, "striker_contact_s": 0.01, "friction_ripple": 0.5}
    assert o.cup_overrides["metal"] == {"taper_deg": 4.0, "striker_contact_s": 0.003}
    # Absent: each cup's own taper, and 5 ms hits on every cup.
    assert overrides({}).cup_overrides == {m: {"striker_contact_s": 0.005} for m in ("metal", "plastic", "paper")}


def test_calibrate_writes_its_line_and_an_override_changes_the_numbers(quick_lines, tmp_path):
    default, tilted = quick_lines
    assert list(default) == LINE_KEYS and list(tilted) == LINE_KEYS
    assert default["cfg"] == {"quick": True} and tilted["cfg"] == {"quick": True, "tilt": 25.0}
    assert default["slipped"] == 6 and default["rep_slipped"] == 18  # --quick: 6 Table III rows, 3 trials each
    # A steeper FSR carries more of the wall friction: the no-slip knocks ring harder in the reading.
    assert tilted["ns_max_d1sq"] > default["ns_max_d1sq"]
    assert tilted["separability"]["lowest_slip_d1sq_max"] != default["separability"]["lowest_slip_d1sq_max"]
    # The command, in a process of its own, prints and appends the line computed here after the tilted run:
    # the tilt was a parameter of that run only.
    out = tmp_path / "lines.jsonl"
    result = run_module("eval.experiments.calibrate", json.dumps({"quick": True}), str(out))
    assert result.returncode == 0, result.stderr
    lines = out.read_text().splitlines()
    assert lines == [result.stdout.strip()] and json.loads(lines[0]) == default


def test_calibrate_refuses_a_bad_configuration_in_one_line(capsys):
    from eval.experiments.calibrate import main

    for cfg in ('{"quik": true}', '{"tilt": 99}', '{"materials": {"paper": {"bogus": 1}}}', "{nope"):
        assert main([cfg]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and len(err.strip().splitlines()) == 1, err


def test_product_expands_a_spec_and_appends_one_line_per_set(quick_lines, tmp_path):
    from eval.experiments.product import configs

    spec = {"seed": [0, 1], "contact_s.paper": [0.005], "taper.metal": [0.75]}
    assert configs(spec) == [
        {"seed": 0, "contact_s": {"paper": 0.005}, "taper": {"metal": 0.75}},
        {"seed": 1, "contact_s": {"paper": 0.005}, "taper": {"metal": 0.75}},
    ]
    out = tmp_path / "product.jsonl"
    result = run_module("eval.experiments.product", '{"quick": [true], "tilt": [25.0]}', str(out))
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("1 parameter sets")
    assert [json.loads(line) for line in out.read_text().splitlines()] == [quick_lines[1]]


def test_search_and_grid_draw_the_committed_sets(capsys):
    from eval.experiments import grid, search

    for argv, committed in (
        (["--space", "wide", "--n", "185", "--seed", "1"], "wide.jsonl"),
        (["--space", "per_material", "--n", "10", "--seed", "3"], "per_material.jsonl"),
    ):
        assert search.main([*argv, "--dry-run"]) == 0
        assert printed_cfgs(capsys.readouterr().out) == cfgs_of(SEARCH / committed), committed
    for name, committed in (("taper", "taper_grid.jsonl"), ("paper_texture", "paper_texture_grid.jsonl")):
        assert grid.main(["--grid", name, "--dry-run"]) == 0
        assert printed_cfgs(capsys.readouterr().out) == cfgs_of(SEARCH / committed), committed
    assert search.main(["--n", "2"]) == 2 and "--out" in capsys.readouterr().err


def test_levers_tabulate_the_committed_lines_and_run_only_the_missing_sets(tmp_path, capsys):
    from eval.experiments import levers

    assert levers.main(["--table", str(SEARCH / "levers.jsonl")]) == 0
    assert capsys.readouterr().out == (SEARCH / "levers.txt").read_text().rstrip("\n") + "\n"
    assert levers.main([str(tmp_path / "none.jsonl"), "--dry-run"]) == 0
    assert printed_cfgs(capsys.readouterr().out) == cfgs_of(SEARCH / "levers.jsonl")
    partial = tmp_path / "levers.jsonl"
    partial.write_text("".join(line + "\n" for line in (SEARCH / "levers.jsonl").read_text().splitlines()[1:]))
    assert levers.main([str(partial), "--dry-run", "--quick"]) == 0
    first = json.loads((SEARCH / "levers.jsonl").read_text().splitlines()[0])["cfg"]
    assert [json.loads(line) for line in capsys.readouterr().out.splitlines()] == [{**first, "quick": True}]


def test_summarize_reproduces_the_committed_summary(capsys):
    from eval.experiments import summarize

    assert summarize.main(["--dir", str(SEARCH)]) == 0
    assert capsys.readouterr().out == (SEARCH / "summary.txt").read_text()


def test_knock_phases_reproduces_the_committed_metal_line(capsys):
    from eval.experiments import knock_phases

    assert knock_phases.main(["metal", "0.22", "2.5", "1.0", "{}", "0.00275"]) == 0
    assert capsys.readouterr().out.splitlines() == (SEARCH / "knock_phases.txt").read_text().splitlines()[:1]


def test_rest_phases_reproduces_the_committed_table(capsys):
    from eval.experiments import rest_phases

    assert rest_phases.main([]) == 0
    assert capsys.readouterr().out == (PLACEMENT / "rest_phases.txt").read_text()


def test_placement_check_runs_both_placements():
    result = run_module("eval.experiments.placement_check", "--episodes", "1", "--policy", "rule-based")
    assert result.returncode == 0, result.stderr
    header, *rows = result.stdout.splitlines()
    assert header.split()[:2] == ["policy", "placement"] and len(header.split()) == 8
    assert [r.split()[:2] for r in rows] == [["rule-based", "0"], ["rule-based", "drawn"]]
    values = [[float(v) for v in r.split()[2:]] for r in rows]
    assert all(math.isfinite(v) for row in values for v in row) and all(0.0 <= row[0] <= 1.0 for row in values)
    assert values[0] != values[1]  # the drawn placement takes a draw more: another sensor noise, at least


def test_results_hold_no_code_and_the_experiments_patch_nothing():
    assert not sorted((ROOT / "results").rglob("*.py"))
    for path in (ROOT / "eval" / "experiments").glob("*.py"):
        assert "sys.path" not in path.read_text(), path
