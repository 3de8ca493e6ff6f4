"""``python -m train.sweep`` for real, at --quick budgets: the report, resuming, a failing
trial (the Ray backend: ``test_sweep_ray.py``)."""

import csv
import json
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
    assert len(trials) == 7 and all(t["status"] == "done" for t in trials.values())
    assert all(t["scenarios"] == "train,stress" for t in trials.values())  # both sets dealt to the envs
    report = (out / "report.md").read_text()
    for fs in ("fsr_window", "+weight_fft", "+slip_dwt", "+grip_decline", "papers", "papers+load", "papers+load+stiffness"):
        assert f"`{fs}`" in report
    assert "rule-based controller" in report and (out / "ablation.png").exists()
    with (out / "ablation_paired.csv").open() as fh:
        paired = list(csv.DictReader(fh))
    assert {p["feature_set"] for p in paired} == {"+weight_fft", "+slip_dwt", "+grip_decline", "papers", "papers+load", "papers+load+stiffness"}  # each against fsr_window


def _running_children(pid: int) -> list[int]:
    """The live processes whose parent is ``pid`` (read from Linux's /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            state, parent = stat.read_text().rsplit(")", 1)[1].split()[:2]
        except (OSError, ValueError):
            continue  # it ended while we looked
        if int(parent) == pid and state != "Z":
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_a_terminated_sweep_ends_the_trials_it_was_running(tmp_path):
    import signal
    import time

    config = small_config(tmp_path, feature_sets={"fsr_window": ["fsr_window"]}, seeds=[0], timesteps={"ppo": 200_000}, eval_episodes=1)
    out = tmp_path / "sweep"
    proc = subprocess.Popen([sys.executable, "-m", "train.sweep", str(config), "--out", str(out), "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    started = out / "trials" / "fsr_window-ppo-train-s0" / "run" / "config.yml"
    deadline = time.monotonic() + 300
    while not started.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()[1]  # training its trial
    workers = _running_children(proc.pid)
    proc.send_signal(signal.SIGTERM)  # what pkill and a batch scheduler send
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "interrupted: the same command resumes" in stderr and "Traceback" not in stderr
    deadline = time.monotonic() + 30
    while any(map(_alive, workers)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert workers and not [w for w in workers if _alive(w)]  # no trial left training on its own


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

    # Repaired, the failed trial resumes from its checkpoint and the sweep completes, though its
    # sweep.yml was recorded before a setting existed (that setting at its default).
    (checkpoint / "model.zip").write_bytes(good)
    recorded = out / "sweep.yml"
    lines = recorded.read_text().splitlines(True)
    assert "scenario_env_kwargs: {}\n" in lines
    recorded.write_text("".join(line for line in lines if not line.startswith("scenario_env_kwargs:")))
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
        ({"scenario_env_kwargs": {"stress": {"excess_force_weight": 0.1}}}, "scenario_env_kwargs names 'stress', which no scenario_sets entry trains on (train)"),
        ({"scenario_sets": ["train,stress"], "scenario_env_kwargs": {"stress": {"excess_force_weight": -1}}}, "env_kwargs: excess_force_weight must be"),
        ({"scenario_sets": ["train,stress"], "scenario_env_kwargs": {"stress": 0.1}}, "scenario_env_kwargs.stress must be a mapping"),
    ):
        refused = run(small_config(tmp_path, **changes), "--quick", "--out", tmp_path / "r")
        assert refused.returncode == 2 and message in refused.stderr and "Traceback" not in refused.stderr, (changes, refused.stderr)
        assert len(refused.stderr.strip().splitlines()) == 1 and not (tmp_path / "r").exists()
    missing = run(tmp_path / "nope.yml", "--out", tmp_path / "o")
    assert missing.returncode == 2 and "nope.yml" in missing.stderr
    binary = tmp_path / "binary.yml"
    binary.write_bytes(bytes(range(256)))
    not_text = run(binary, "--out", tmp_path / "o")
    assert not_text.returncode == 2 and "binary.yml is not a text file" in not_text.stderr and len(not_text.stderr.strip().splitlines()) == 1
    # A folder holding another sweep is not overwritten.
    out = tmp_path / "held"
    out.mkdir()
    (out / "sweep.yml").write_text("name: other\n")
    clash = run(small_config(tmp_path), "--quick", "--out", out)
    assert clash.returncode == 2 and "different sweep" in clash.stderr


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


def test_per_set_env_kwargs_reach_the_trials_that_train_on_that_set(tmp_path):
    from train.sweep import SweepConfig

    per_set = {"stress": {"excess_force_weight": 0.1}}
    path = small_config(tmp_path, scenario_sets=["train", "train,stress"], env_kwargs={"excess_force_weight": 0.5}, scenario_env_kwargs=per_set)
    config = SweepConfig.load(path)
    by_sets = {t["scenarios"]: config.train_config(t) for t in config.trials()}
    assert by_sets["train"].scenario_env_kwargs == {}  # TrainConfig refuses a set the run does not train on
    assert by_sets["train,stress"].scenario_env_kwargs == per_set
    assert by_sets["train"].env_kwargs == by_sets["train,stress"].env_kwargs == {"excess_force_weight": 0.5}
    # The evaluation takes a set's own keyword arguments where it evaluates on that set.
    assert config.eval_env_kwargs() == {"excess_force_weight": 0.5}
    on_stress = SweepConfig.load(small_config(tmp_path, scenario_sets=["train,stress"], eval_scenarios="stress", env_kwargs={"excess_force_weight": 0.5}, scenario_env_kwargs=per_set))
    assert on_stress.eval_env_kwargs() == {"excess_force_weight": 0.1}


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


def test_code_edited_during_a_sweep_is_named_and_fails_the_trial_before_training(tmp_path):
    import shutil

    from envs.cli import PROJECT_ROOT, changed_source, source_files
    from train.sweep import STATUS_FAILED, SweepConfig, run_trial

    # The digest follows the files on disk: an edit, a new module, a removal, each named.
    root = tmp_path / "project"
    shutil.copytree(PROJECT_ROOT / "train", root / "train", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "train" / "out").mkdir()
    before = source_files(root, skip=root / "train" / "out")
    assert "train/run.py" in before and "train/sweeps/ablation.yml" in before and not any(k.endswith(".md") for k in before)
    (root / "train" / "out" / "config.yml").write_text("a trial's own files\n")  # an output folder in a package
    assert changed_source(before, root, skip=root / "train" / "out") is None
    (root / "train" / "run.py").write_text((root / "train" / "run.py").read_text() + "# edited\n")
    assert changed_source(before, root, skip=root / "train" / "out") == "train/run.py (edited)"
    before = source_files(root)
    (root / "train" / "new.py").write_text("")
    assert changed_source(before, root) == "train/new.py (added)"
    (root / "train" / "new.py").unlink()
    (root / "train" / "config.py").unlink()
    assert changed_source(before, root) == "train/config.py (removed)"

    # A sweep whose code changed since it started: the trial fails, untrained, to resume later.
    config = SweepConfig.load(small_config(tmp_path), quick=True)
    trial = config.trials()[0]
    started = source_files(skip=tmp_path)
    started["train/run.py"] = "0" * 64
    result = run_trial(trial, str(tmp_path / "sweep"), config, started)
    assert result["status"] == STATUS_FAILED
    assert result["error"] == "SourceChanged: train/run.py (edited) changed since the sweep started; the same command, run again, resumes this trial with the code as it is then"
    assert not (tmp_path / "sweep" / "trials" / trial["id"] / "run").exists()


# -- damaged evaluations, sweep names, Ray's address --------------------------------------


@pytest.fixture(scope="module")
def named_sweep(tmp_path_factory):
    """A one-trial --quick sweep named ``../../../x``, run without --out from a folder three
    levels down: (where it ran, its config, the sweep folder it wrote)."""
    root = tmp_path_factory.mktemp("named")
    cwd = root / "a" / "b" / "c"
    cwd.mkdir(parents=True)
    config = small_config(root, name="../../../x", feature_sets={"fsr_window": ["fsr_window"]})
    data = yaml.safe_load(config.read_text())
    data["quick"]["seeds"] = [0]
    config.write_text(yaml.safe_dump(data))
    result = subprocess.run([sys.executable, "-m", "train.sweep", str(config), "--quick", "--no-progress", "--workers", "1"], capture_output=True, text=True, timeout=900, cwd=cwd)
    assert result.returncode == 0, result.stderr[-2000:]
    return root, cwd, config, cwd / "runs" / "sweeps" / "x"


def test_a_sweep_name_is_cleaned_like_a_trial_id_and_stays_in_runs(named_sweep):
    from envs.cli import safe_name

    root, cwd, _, folder = named_sweep
    assert safe_name("../../../x") == folder.name and (folder / "sweep.yml").is_file() and (folder / "report.md").is_file()
    assert sorted(p.name for p in root.iterdir()) == ["a", "small.yml"]  # nothing written above runs/
    assert sorted(p.name for p in (cwd / "runs" / "sweeps").iterdir()) == [folder.name]
    assert "# Ablation sweep `../../../x`" in (folder / "report.md").read_text()  # the name itself is kept for the report
    for name in ("..", "", "a/../../b", ".hidden"):
        assert "/" not in safe_name(name) and not safe_name(name).startswith(".") and safe_name(name)


def test_a_truncated_evaluation_is_refused_then_evaluated_again(named_sweep):
    _, cwd, config, folder = named_sweep
    trial = "fsr_window-ppo-train-s0"
    episodes = folder / "trials" / trial / "eval" / "episodes.csv"
    whole = episodes.read_text()
    lines = whole.splitlines(keepends=True)
    assert len(lines) == 3  # the header and 2 episodes
    episodes.write_text("".join(lines[:2]))  # truncated to 1 of its 2 episodes

    def again():
        return subprocess.run([sys.executable, "-m", "train.sweep", str(config), "--quick", "--no-progress", "--workers", "1"], capture_output=True, text=True, timeout=900, cwd=cwd)

    refused = again()
    assert refused.returncode == 1, refused.stderr[-2000:]
    failed = [line for line in refused.stderr.splitlines() if line.startswith("failed:")]
    assert failed == [f"failed: {trial}: damaged evaluation: {episodes.relative_to(cwd)} holds 1 of its 2 episodes; the next run of the sweep evaluates it again"], refused.stderr
    assert "Traceback" not in refused.stderr
    assert read_trials(folder)[trial]["status"] == "failed" and "Failed trials" in (folder / "report.md").read_text()
    with (folder / "ablation.csv").open() as fh:
        assert not list(csv.DictReader(fh))  # nothing reported from the damaged file

    # The next run evaluates it again (its training is kept) and the report is whole.
    mtime = (folder / "trials" / trial / "run" / "final_model.zip").stat().st_mtime_ns
    fixed = again()
    assert fixed.returncode == 0, fixed.stderr[-2000:]
    assert episodes.read_text() == whole and read_trials(folder)[trial]["status"] == "done"
    assert (folder / "trials" / trial / "run" / "final_model.zip").stat().st_mtime_ns == mtime

    # A value cut mid-row, or made non-finite, is refused the same way.
    from train.sweep import SweepConfig
    from train.sweep_report import evaluation_problem

    quick = SweepConfig.load(config, quick=True)
    episodes.write_text(whole[: len(whole) - 40])
    assert "has no finite" in evaluation_problem(episodes, quick)
    header, first, second = lines
    column = header.strip().split(",").index("episode_return")
    cells = second.rstrip("\n").split(",")
    cells[column] = "nan"
    episodes.write_text(header + first + ",".join(cells) + "\n")
    assert evaluation_problem(episodes, quick).endswith("has no finite episode_return")
    episodes.write_text(header + first + first)
    assert "does not hold the scenario seeds" in evaluation_problem(episodes, quick)
    episodes.write_text(whole)
    assert evaluation_problem(episodes, quick) is None
