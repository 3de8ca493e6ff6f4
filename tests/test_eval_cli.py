"""``python -m eval`` for real: a tiny trained run, the rule-based controller and zero on
the same scenarios, twice; and the bad inputs it must survive."""

import csv
import json
import shutil
import subprocess
import sys

import pytest
import yaml

from test_train_cli import ctrl_c_stops_it


def run(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "tiny"
    result = run("train", "--no-progress", "--timesteps", 128, "--eval-freq", 0, "--features", "fsr_window,slip_dwt", "--out", out, "--hyperparams", "n_steps=64", "batch_size=32")
    assert result.returncode == 0, result.stderr
    return out


def read_csv(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


def evaluate(out, *policies, extra=()):
    args = ["eval", "--no-progress", "--episodes", 3, "--seed", 7, "--trace-episodes", 2, "--out", out, *extra]
    for p in policies:
        args += ["--policy", p]
    return run(*args)


def test_same_command_same_numbers_and_paired_scenarios(tiny_run, tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        result = evaluate(out, tiny_run, "rule-based", "zero")
        assert result.returncode == 0, result.stderr
    for name in ("episodes.csv", "summary.csv", "paired.csv", "groups.csv"):
        assert (first / name).read_text() == (second / name).read_text(), name
    rows = read_csv(first / "episodes.csv")
    assert len(rows) == 9
    by_policy = {}
    for r in rows:
        by_policy.setdefault(r["policy"], []).append((r["scenario_seed"], r["material"], r["mass_kg"], r["n_impulses"]))
    assert len(by_policy) == 3 and len({tuple(v) for v in by_policy.values()}) == 1  # the same scenarios
    assert all(float(r["effort_n"]) == 0.0 for r in rows if r["policy"] == "zero")
    # Each cup's class is its material and its mass against train's range, and groups.csv counts by it.
    from envs.scenarios import cup_class

    assert all(r["cup_class"] == cup_class(r["material"], float(r["mass_kg"])) for r in rows)
    groups = [g for g in read_csv(first / "groups.csv") if g["group_by"] == "cup_class" and g["policy"] == "zero"]
    classes = [r["cup_class"] for r in rows if r["policy"] == "zero"]
    assert {g["group"]: int(g["episodes"]) for g in groups} == {c: classes.count(c) for c in set(classes)}
    summary = read_csv(first / "summary.csv")
    assert [r["policy"] for r in summary] == [str(tiny_run), "rule-based", "zero"]
    for column in ("dropped", "dropped_ci_low", "dropped_wilson_high", "slip_distance_mm_ci_high", "episode_return_iqm", "safety_margin"):
        assert column in summary[0]
    paired = read_csv(first / "paired.csv")
    assert {r["policy"] for r in paired} == {str(tiny_run), "zero"} and {r["baseline"] for r in paired} == {"rule-based"}
    for name in ("report.md", "traces.png", "metrics.png", "tradeoff.png", "episodes.parquet", "summary.json", "run.json"):
        assert (first / name).exists(), name
    import pandas as pd

    assert len(pd.read_parquet(first / "episodes.parquet")) == 9


def test_a_rerun_reuses_the_policies_already_evaluated(tmp_path):
    out = tmp_path / "e"
    assert evaluate(out, "zero", extra=["--no-figures"]).returncode == 0
    first = (out / "episodes.csv").read_text()
    again = evaluate(out, "zero", extra=["--no-figures"])
    assert again.returncode == 0 and "reusing" in again.stdout
    assert (out / "episodes.csv").read_text() == first and (out / "report.md").exists()
    # Rows written before a column existed (a copy without a git commit keeps the same key) are run again.
    cache = next((out / "policies").glob("*.json"))
    data = json.loads(cache.read_text())
    for row in data["rows"]:
        del row["cup_class"]
    cache.write_text(json.dumps(data))
    stale = evaluate(out, "zero", extra=["--no-figures"])
    assert stale.returncode == 0 and "reusing" not in stale.stdout
    assert (out / "episodes.csv").read_text() == first


def test_an_out_folder_holding_another_evaluation_is_refused_and_kept(tmp_path):
    out = tmp_path / "e"
    assert evaluate(out, "zero", extra=["--no-figures"]).returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    other = run("eval", "--no-progress", "--episodes", 4, "--seed", 7, "--policy", "zero", "--no-figures", "--out", out)
    assert other.returncode == 2 and "Traceback" not in other.stderr and len(other.stderr.strip().splitlines()) == 1
    assert f"--out {out} holds another run" in other.stderr and "episodes" in other.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before


def test_an_out_folder_holding_another_commands_run_is_refused(tmp_path):
    for made_by in ({"command": "python -m train --out runs/x", "seed": 0, "status": "done"}, {"command": "python -m eval.paper --quick", "seed": 0}, ["not", "a", "record"]):
        out = tmp_path / "held"
        out.mkdir(exist_ok=True)
        (out / "run.json").write_text(json.dumps(made_by))
        result = run("eval", "--no-progress", "--episodes", 1, "--policy", "zero", "--no-figures", "--out", out)
        assert result.returncode == 2 and "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
        assert ("another command" if isinstance(made_by, dict) else "unreadable run.json") in result.stderr
        assert json.loads((out / "run.json").read_text()) == made_by and sorted(p.name for p in out.iterdir()) == ["run.json"]


def test_fewer_episodes_than_the_default_traces_need_no_trace_option(tmp_path):
    result = run("eval", "--no-progress", "--episodes", 1, "--policy", "zero", "--out", tmp_path / "one")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "one" / "traces.png").exists()


def test_bad_policies_are_reported_and_the_others_still_written(tiny_run, tmp_path):
    corrupt = tmp_path / "corrupt"
    shutil.copytree(tiny_run, corrupt)
    (corrupt / "final_model.zip").write_bytes(b"not a zip")
    other_features = tmp_path / "other_features"
    shutil.copytree(tiny_run, other_features)
    config = yaml.safe_load((other_features / "config.yml").read_text())
    config["features"] = ["fsr_window"]  # 4 observations fewer than the model was trained on
    (other_features / "config.yml").write_text(yaml.safe_dump(config))
    out = tmp_path / "out"
    result = evaluate(out, tmp_path / "missing", corrupt, other_features, "zero", extra=["--no-figures"])
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 3
    assert "no such model file" in errors[0] and "is not a loadable" in errors[1] and "another feature set" in errors[2]
    rows = read_csv(out / "episodes.csv")
    assert {r["policy"] for r in rows} == {"zero"} and len(rows) == 3
    assert len(json.loads((out / "run.json").read_text())["failures"]) == 3


@pytest.mark.parametrize(
    "args,message",
    [(["--scenarios", "moon"], "--scenarios must be one of"), (["--episodes", "0"], "--episodes must be >= 1"), (["--video", "5"], "--video must be between")],
)
def test_bad_options_are_one_line_errors(tmp_path, args, message):
    result = run("eval", "--policy", "zero", "--out", tmp_path / "x", "--episodes", 3, *args)
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_video_of_an_episode(tmp_path):
    result = evaluate(tmp_path / "v", "zero", extra=["--video", "1", "--no-figures"])
    assert result.returncode == 0, result.stderr
    video = tmp_path / "v" / "videos" / "zero_seed7.mp4"
    import imageio.v2 as imageio

    reader = imageio.get_reader(video)
    first = reader.get_data(0)
    assert first.shape[1] == 480 + 480 and reader.count_frames() == 200


def test_parallel_workers_give_the_serial_numbers(tmp_path):
    serial, parallel = tmp_path / "serial", tmp_path / "parallel"
    assert evaluate(serial, "rule-based", extra=["--no-figures"]).returncode == 0
    result = evaluate(parallel, "rule-based", extra=["--no-figures", "--workers", "2"])
    assert result.returncode == 0, result.stderr
    assert (serial / "episodes.csv").read_text() == (parallel / "episodes.csv").read_text()


def interquartile_mean(values):
    """The mean of the empirical quantile function over [0.25, 0.75]: each of the n sorted
    values holds [i/n, (i+1)/n] of it, weighted by its overlap with the middle half (for n
    divisible by 4 this is scipy.stats.trim_mean(values, 0.25); for n = 3 the weights are
    1/4, 1, 1/4)."""
    import numpy as np

    x = np.sort(np.asarray(values, dtype=float))
    n = x.size
    lo, hi = np.arange(n) / n, np.arange(1, n + 1) / n
    overlap = np.clip(np.minimum(hi, 0.75) - np.maximum(lo, 0.25), 0.0, None)
    return float(np.sum(overlap * x) / 0.5)


def test_summary_agrees_with_the_episodes_and_the_episodes_with_the_env(tmp_path):
    # Training scenarios 7-9: the zero policy drops the cup in 8 and not in 7 or 9.
    import gymnasium as gym
    import numpy as np

    import envs

    out = tmp_path / "e"
    result = evaluate(out, "rule-based", "zero", extra=["--scenarios", "train", "--seed", 7, "--no-figures"])
    assert result.returncode == 0, result.stderr
    episodes = read_csv(out / "episodes.csv")
    summary = {r["policy"]: r for r in read_csv(out / "summary.csv")}
    assert set(summary) == {"rule-based", "zero"}
    for policy, row in summary.items():
        mine = [r for r in episodes if r["policy"] == policy]
        assert [int(r["scenario_seed"]) for r in mine] == [7, 8, 9] and int(row["episodes"]) == 3
        assert {r["dropped"] for r in mine} <= {"True", "False"}
        dropped = [r["dropped"] == "True" for r in mine]
        assert float(row["dropped"]) == pytest.approx(sum(dropped) / 3, abs=1e-12)
        returns = [float(r["episode_return"]) for r in mine]
        assert float(row["episode_return_iqm"]) == pytest.approx(interquartile_mean(returns), rel=1e-12)
        assert float(row["episode_return"]) == pytest.approx(sum(returns) / 3, rel=1e-12)
    assert float(summary["zero"]["dropped"]) == pytest.approx(1 / 3)  # so the mean is not trivially 0
    # The zero policy's episodes run again here: the "train" set, reset with the scenario
    # seed, zero added force until the episode ends, the evaluator's default options.
    slid = []
    for row in (r for r in episodes if r["policy"] == "zero"):
        env = gym.make(envs.ENV_ID, scenario="train")
        env.reset(seed=int(row["scenario_seed"]))
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
            steps, done = steps + 1, terminated or truncated
        slid.append(info["slip_distance_m"])
        assert float(row["slip_distance_mm"]) == pytest.approx(info["slip_distance_m"] * 1000.0, rel=1e-12)
        assert row["dropped"] == str(info["dropped"]) and int(row["episode_steps"]) == steps
    assert max(slid) > 0  # the comparison covers a slide


@pytest.mark.parametrize("stop", ["SIGINT", "SIGTERM"], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_is_one_message_and_the_finished_policies_are_kept(tmp_path, stop):
    import signal
    import time

    out = tmp_path / "e"
    cmd = [sys.executable, "-m", "eval", "--no-progress", "--episodes", 150, "--policy", "zero", "--policy", "rule-based", "--no-figures", "--out", str(out)]
    proc = subprocess.Popen(list(map(str, cmd)), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ctrl_c_stops_it)
    deadline = time.monotonic() + 240
    while not list((out / "policies").glob("zero*.json")) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()[1]  # still evaluating rule-based
    proc.send_signal(getattr(signal, stop))
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "interrupted" in stderr and "Traceback" not in stderr
    again = run("eval", "--no-progress", "--episodes", 150, "--policy", "zero", "--no-figures", "--out", out)
    assert again.returncode == 0 and "reusing its 150 episodes" in again.stdout


def test_a_plain_sb3_zip_is_benchmarked_with_the_features_its_shape_or_the_user_gives(tiny_run, tmp_path):
    plain = tmp_path / "plain"  # the model and its statistics, without the run's config.yml
    plain.mkdir()
    shutil.copy(tiny_run / "final_model.zip", plain / "model.zip")
    shutil.copy(tiny_run / "vecnormalize.npz", plain / "vecnormalize.npz")
    args = ("--episodes", 2, "--seed", 3, "--no-figures", "--no-progress")
    ambiguous = run("eval", "--policy", plain / "model.zip", "--out", tmp_path / "a", *args)
    assert ambiguous.returncode == 1 and "pass --features (groups that fit: fsr_window,weight_fft; fsr_window,slip_dwt; fsr_window,events; fsr_window,grip_decline,load,stiffness; fsr_window,grip_decline,load,true_mass; fsr_window,load,stiffness,true_mass)" in ambiguous.stderr
    wrong = run("eval", "--policy", plain / "model.zip", "--features", "fsr_window,weight_fft", "--out", tmp_path / "w", *args)
    assert wrong.returncode == 1 and "was trained on features fsr_window,slip_dwt" in wrong.stderr
    given = run("eval", "--policy", plain / "model.zip", "--features", "slip_dwt,fsr_window", "--out", tmp_path / "g", *args)
    assert given.returncode == 0, given.stderr
    same = run("eval", "--policy", tiny_run / "final_model.zip", "--out", tmp_path / "r", *args)
    returns = [[row["episode_return"] for row in csv.DictReader((tmp_path / name / "episodes.csv").open())] for name in ("g", "r")]
    assert returns[0] == returns[1]  # the same model and statistics: the same episodes


def test_env_kwargs_set_the_evaluations_conditions_and_bad_ones_are_one_line(tmp_path):
    short = run("eval", "--policy", "zero", "--episodes", 1, "--env-kwargs", "episode_duration_s=0.5", "--out", tmp_path / "s", "--no-figures", "--no-progress")
    assert short.returncode == 0, short.stderr
    assert [row["episode_steps"] for row in csv.DictReader((tmp_path / "s" / "episodes.csv").open())] == ["50"]
    bad = run("eval", "--policy", "zero", "--env-kwargs", "episode_duration_s=-1", "--out", tmp_path / "b")
    assert bad.returncode == 2 and bad.stderr.startswith("error: --env-kwargs: episode_duration_s") and not (tmp_path / "b").exists()


def test_each_policy_acts_in_its_own_action_unit(tmp_path):
    import gymnasium as gym
    import numpy as np

    import envs
    from agents import RuleBasedController
    from eval.episodes import run_episodes
    from eval.policies import LoadedPolicy, load_policy

    refused = run("eval", "--policy", "zero", "--env-kwargs", "action_unit=desired", "--out", tmp_path / "r")
    assert refused.returncode == 2 and "action_unit is each policy's own (its run's config.yml)" in refused.stderr and not (tmp_path / "r").exists()
    # Options that say "desired" do not reach the controller, which commands newtons ...
    controller = load_policy("rule-based")
    newton_rows, _ = run_episodes(controller, "heldout", [3], env_kwargs={"episode_duration_s": 0.3})
    pinned_rows, _ = run_episodes(controller, "heldout", [3], env_kwargs={"episode_duration_s": 0.3, "action_unit": "desired"})
    assert pinned_rows == newton_rows
    # ... while a policy trained in multiples of F_d acts in them: 0.5 is half the user's force.
    half = LoadedPolicy("half", lambda obs: np.full(1, 0.5, dtype=np.float32), lambda: None, None, None, {"action_unit": "desired"})
    newtons = LoadedPolicy("half-newton", lambda obs: np.full(1, 0.5, dtype=np.float32), lambda: None, None, None)
    (relative,), _ = run_episodes(half, "heldout", [3], env_kwargs={"episode_duration_s": 0.3})
    (absolute,), _ = run_episodes(newtons, "heldout", [3], env_kwargs={"episode_duration_s": 0.3})
    assert relative["mean_grip_force_n"] != absolute["mean_grip_force_n"]
    with pytest.raises(ValueError, match="the rule-based controller commands newtons"):
        RuleBasedController.for_env(gym.make(envs.ENV_ID, action_unit="desired"))
