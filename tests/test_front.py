"""python -m eval.front on real evaluator folders: the points worked by hand from their summaries,
and one-line refusals of folders it cannot use."""

import csv
import json
import shutil
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", *map(str, args)], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def evaluations(tmp_path_factory):
    root = tmp_path_factory.mktemp("front")
    folders = {}
    for name in ("heldout", "stress"):
        folders[name] = root / name
        result = run("eval", "--policy", "zero", "--policy", "rule-based", "--scenarios", name, "--episodes", 2, "--seed", 7, "--out", folders[name], "--no-progress", "--no-figures")
        assert result.returncode == 0, result.stderr
    return folders


def summaries(folder):
    return json.loads((folder / "summary.json").read_text())["policies"]


def test_a_policy_on_both_sets_is_one_point_against_the_controller(evaluations, tmp_path):
    out = tmp_path / "front"
    result = run("eval.front", evaluations["heldout"], evaluations["stress"], "--out", out)
    assert result.returncode == 0, result.stderr
    with (out / "front.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["policy"] for r in rows] == ["zero"]  # the controller is the reference, not a point
    held, stress = summaries(evaluations["heldout"]), summaries(evaluations["stress"])
    row = rows[0]
    assert float(row["heldout_grip_ratio"]) == pytest.approx(held["zero"]["mean_grip_force_n"] / held["rule-based"]["mean_grip_force_n"])
    assert float(row["stress_lost_minus_controller_points"]) == pytest.approx(100 * (stress["zero"]["lost"] - stress["rule-based"]["lost"]))
    assert float(row["heldout_margin_median"]) == pytest.approx(held["zero"]["safety_margin_median"])
    assert (row["episodes"], row["first_seed"]) == ("2", "7")
    assert (out / "front.png").stat().st_size > 0
    assert json.loads((out / "run.json").read_text())["status"] == "done"


def test_the_controller_may_come_from_another_folder_on_the_same_scenarios(evaluations, tmp_path):
    # A screening folder often holds the learnt policies only; the controller's folder is passed beside it.
    alone = tmp_path / "zero_alone"
    shutil.copytree(evaluations["stress"], alone)
    data = json.loads((alone / "summary.json").read_text())
    del data["policies"]["rule-based"]
    (alone / "summary.json").write_text(json.dumps(data))
    out = tmp_path / "front"
    assert run("eval.front", alone, evaluations["heldout"], "--out", out).returncode == 2  # no controller on stress
    result = run("eval.front", alone, evaluations["heldout"], evaluations["stress"], "--out", out)
    assert result.returncode == 0, result.stderr


def _edited(source, target, edit):
    shutil.copytree(source, target)
    data = json.loads((target / "summary.json").read_text())
    edit(data)
    (target / "summary.json").write_text(json.dumps(data))
    return target


@pytest.mark.parametrize("case,message", [
    ("empty", "holds no summary.json"),
    ("train", "evaluates 'train'; only heldout and stress evaluations make the front"),
    ("other_controller", "hold different rule-based results on the same scenarios"),
    ("unpaired", "no policy is evaluated on both heldout and stress"),
])
def test_folders_it_cannot_use_are_one_line_errors(evaluations, tmp_path, case, message):
    held, stress = evaluations["heldout"], evaluations["stress"]
    if case == "empty":
        (tmp_path / "empty").mkdir()
        folders = [tmp_path / "empty", stress]
    elif case == "train":
        folders = [_edited(held, tmp_path / "train", lambda d: d["meta"].update(scenarios="train")), stress]
    elif case == "other_controller":
        folders = [held, stress, _edited(stress, tmp_path / "other", lambda d: d["policies"]["rule-based"].update(lost=0.5))]
    else:
        folders = [held, _edited(stress, tmp_path / "seed", lambda d: d["meta"].update(first_seed=8))]
    result = run("eval.front", *folders, "--out", tmp_path / "out")
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "out").exists()
