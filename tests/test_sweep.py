"""``python -m train.sweep`` for real, at --quick budgets: the report, resuming, a failing
trial, and the Ray backend on a local Ray instance."""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ABLATION = Path(__file__).resolve().parents[1] / "train" / "sweeps" / "ablation.yml"


def run(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "train.sweep", *map(str, args)], capture_output=True, text=True, timeout=timeout)


def small_config(tmp_path, **changes):
    """The shipped ablation cut to two feature sets x PPO x two seeds."""
    data = yaml.safe_load(ABLATION.read_text())
    data.update(name="small", feature_sets={"fsr_window": ["fsr_window"], "+slip_dwt": ["fsr_window", "slip_dwt"]}, algos=["ppo"], seeds=[0, 1], scenario_sets=["train"])
    data["quick"] = {**data["quick"], "seeds": [0, 1]}
    data.update(changes)
    path = tmp_path / "small.yml"
    path.write_text(yaml.safe_dump(data))
    return path


def read_trials(folder):
    with (folder / "trials.csv").open() as fh:
        return {r["id"]: r for r in csv.DictReader(fh)}


def test_the_shipped_ablation_runs_quick_and_reports(tmp_path):
    out = tmp_path / "ablation"
    result = run(ABLATION, "--quick", "--out", out, "--no-progress", "--workers", 2)
    assert result.returncode == 0, result.stderr
    trials = read_trials(out)
    assert len(trials) == 5 and all(t["status"] == "done" for t in trials.values())
    assert all(t["scenarios"] == "train,stress" for t in trials.values())  # both sets dealt to the envs
    report = (out / "report.md").read_text()
    for fs in ("fsr_window", "+weight_fft", "+slip_dwt", "+grip_decline", "papers"):
        assert f"`{fs}`" in report
    assert "rule-based controller" in report and (out / "ablation.png").exists()
    with (out / "ablation_paired.csv").open() as fh:
        paired = list(csv.DictReader(fh))
    assert {p["feature_set"] for p in paired} == {"+weight_fft", "+slip_dwt", "+grip_decline", "papers"}  # each against fsr_window


def test_resume_skips_done_trials_and_a_failing_trial_does_not_stop_the_others(tmp_path):
    config = small_config(tmp_path)
    out = tmp_path / "sweep"
    first = run(config, "--quick", "--out", out, "--no-progress", "--workers", 2)
    assert first.returncode == 0, first.stderr
    # Break one trial as a crash would: its result lost, its checkpoint corrupt.
    victim = out / "trials" / "plus_slip_dwt-ppo-train-s1"
    (victim / "result.json").unlink()
    run_json = victim / "run" / "run.json"
    json.loads(run_json.read_text())
    run_json.write_text(json.dumps({**json.loads(run_json.read_text()), "status": "running"}))
    checkpoint = victim / "run" / "checkpoints" / (victim / "run" / "checkpoints" / "LATEST").read_text().strip()
    good = (checkpoint / "model.zip").read_bytes()
    (checkpoint / "model.zip").write_bytes(b"corrupt")
    before = {p: p.stat().st_mtime_ns for p in (out / "trials").glob("*/result.json")}

    second = run(config, "--quick", "--out", out, "--no-progress", "--workers", 2)
    assert second.returncode == 1
    assert "plus_slip_dwt-ppo-train-s1" in second.stderr and "Traceback" not in second.stderr
    trials = read_trials(out)
    assert trials["plus_slip_dwt-ppo-train-s1"]["status"] == "failed" and trials["plus_slip_dwt-ppo-train-s1"]["error"]
    assert sum(t["status"] == "done" for t in trials.values()) == 3
    assert all(p.stat().st_mtime_ns == t for p, t in before.items())  # the finished trials were skipped
    assert "Failed trials" in (out / "report.md").read_text() and (victim / "error.log").exists()

    # Repaired, the failed trial resumes from its checkpoint and the sweep completes.
    (checkpoint / "model.zip").write_bytes(good)
    third = run(config, "--quick", "--out", out, "--no-progress", "--workers", 2)
    assert third.returncode == 0, third.stderr
    assert all(t["status"] == "done" for t in read_trials(out).values())
    assert json.loads(run_json.read_text())["resumed_from"] is not None


def test_bad_sweep_configs_are_one_line_errors(tmp_path):
    bad_group = small_config(tmp_path, feature_sets={"x": ["fsr_window", "sonar"]})
    result = run(bad_group, "--quick", "--out", tmp_path / "o")
    assert result.returncode == 2 and "feature set 'x'" in result.stderr and "Traceback" not in result.stderr
    # Refused by the config's own checks, by SB3 or by the environment: before sweep.yml exists.
    for changes, message in (
        ({"eval_seed": -1}, "eval_seed must be an integer >= 0"),
        ({"train_eval_freq": "abc"}, "train_eval_freq must be an integer >= 0"),
        ({"quick": 5}, "quick must be a mapping"),
        ({"hyperparams": {"ppo": {"n_stepz": 3}}}, "hyperparams of ppo: PPO.__init__() got an unexpected keyword argument 'n_stepz'"),
        ({"env_kwargs": {"impulse_rate_hz": -1}}, "env_kwargs: impulse_rate_hz must be"),
    ):
        refused = run(small_config(tmp_path, **changes), "--quick", "--out", tmp_path / "r")
        assert refused.returncode == 2 and message in refused.stderr and "Traceback" not in refused.stderr, (changes, refused.stderr)
        assert len(refused.stderr.strip().splitlines()) == 1 and not (tmp_path / "r").exists()
    missing = run(tmp_path / "nope.yml", "--out", tmp_path / "o")
    assert missing.returncode == 2 and "nope.yml" in missing.stderr
    # A folder holding another sweep is not overwritten.
    out = tmp_path / "held"
    out.mkdir()
    (out / "sweep.yml").write_text("name: other\n")
    clash = run(small_config(tmp_path), "--quick", "--out", out)
    assert clash.returncode == 2 and "different sweep" in clash.stderr


def test_ray_backend_runs_a_two_trial_sweep(tmp_path):
    pytest.importorskip("ray.tune", reason="Ray is an optional extra: pip install 'prosgrasp[ray]'")
    config = small_config(tmp_path, feature_sets={"fsr_window": ["fsr_window"]})
    out = tmp_path / "ray_sweep"
    result = run(config, "--quick", "--backend", "ray", "--workers", 2, "--out", out, "--no-progress")
    assert result.returncode == 0, result.stderr[-2000:]
    trials = read_trials(out)
    assert len(trials) == 2 and all(t["status"] == "done" for t in trials.values())
    assert (out / "ray_results").exists() and (out / "report.md").exists()
    shutil.rmtree(out / "ray_results", ignore_errors=True)


def test_every_training_scenario_set_gets_its_own_rows(tmp_path):
    config = small_config(tmp_path, feature_sets={"fsr_window": ["fsr_window"]}, scenario_sets=["train", "val"])
    data = yaml.safe_load(config.read_text())
    data["quick"]["seeds"] = [0]
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "two_sets"
    result = run(config, "--quick", "--out", out, "--no-progress", "--workers", 2)
    assert result.returncode == 0, result.stderr
    with (out / "ablation.csv").open() as fh:
        table = [r for r in csv.DictReader(fh) if r["metric"] == "episode_return"]
    assert sorted(r["trained_on"] for r in table) == ["train", "val"]
    report = (out / "report.md").read_text()
    assert "trained on `train`" in report and "trained on `val`" in report


def test_quick_overrides_merge_into_nested_hyperparameters(tmp_path):
    from train.sweep import SweepConfig

    path = small_config(tmp_path, algos=["sac"], timesteps={"sac": 100}, hyperparams={"sac": {"learning_starts": 1000, "buffer_size": 20000}}, quick={"timesteps": {"sac": 50}, "hyperparams": {"sac": {"learning_starts": 50}}})
    quick = SweepConfig.load(path, quick=True)
    full = SweepConfig.load(path)
    assert quick.hyperparams["sac"]["learning_starts"] == 50  # the quick value ...
    assert quick.hyperparams["sac"]["buffer_size"] == full.hyperparams["sac"]["buffer_size"] == 20000  # ... and the rest kept


def test_a_damaged_result_file_reads_as_a_trial_to_run_again(tmp_path):
    from train.sweep import _is_done, _read_result

    trial = {"id": "t"}
    path = tmp_path / "trials" / "t" / "result.json"
    path.parent.mkdir(parents=True)
    assert _read_result(path) == {} and not _is_done(tmp_path, trial)  # missing
    for damaged in ("{\"status\": \"do", "[1, 2]", ""):
        path.write_text(damaged)
        assert _read_result(path) == {} and not _is_done(tmp_path, trial)
    path.write_text('{"status": "done", "id": "t"}')
    assert _read_result(path) == {"status": "done", "id": "t"} and _is_done(tmp_path, trial)
