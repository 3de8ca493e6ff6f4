"""``python -m eval.paper --quick`` run for real: the files, the printed rows beside, and determinism."""

import csv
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
