"""The training CLI run for real with tiny budgets: each algorithm, bad input, resume, determinism."""

import json
import shutil
import signal
import subprocess
import sys
import time
import zipfile

import pytest

FAST_PPO = ["--hyperparams", "n_steps=64", "batch_size=32", "n_epochs=2"]


def train(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "train", "--no-progress", *map(str, args)], capture_output=True, text=True, timeout=timeout)


OFF_POLICY = ["--hyperparams", "learning_starts=50", "batch_size=32"]


@pytest.mark.parametrize("algo,extra", [("ppo", FAST_PPO), ("recurrent_ppo", FAST_PPO), ("sac", OFF_POLICY), ("td3", OFF_POLICY), ("tqc", OFF_POLICY), ("crossq", OFF_POLICY)])
def test_each_algorithm_trains_a_few_hundred_steps(tmp_path, algo, extra):
    out = tmp_path / algo
    result = train("--algo", algo, "--timesteps", 256, "--eval-freq", 128, "--eval-episodes", 1, "--checkpoint-freq", 128, "--features", "fsr_window,slip_dwt", "--out", out, *extra)
    assert result.returncode == 0, result.stderr
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "done" and record["steps"] == 256 and record["seed"] == 0
    assert record["packages"]["stable-baselines3"] and "python -m train" in record["command"]
    for name in ("config.yml", "final_model.zip", "vecnormalize.npz", "best_model.zip", "best_vecnormalize.npz"):
        assert (out / name).exists(), name
    latest = out / "checkpoints" / (out / "checkpoints" / "LATEST").read_text()
    assert (latest / "model.zip").exists() and (latest / "rng.json").exists() and not list(out.rglob("*.pkl"))
    assert (latest / "replay_buffer.npz").exists() == (algo not in ("ppo", "recurrent_ppo"))
    assert any((out / "tb").rglob("events.out.tfevents*"))
    if algo == "recurrent_ppo":
        # The evaluator carries the LSTM's state through an episode and clears it at the next:
        # the same scenario twice gives the same episode.
        from eval.episodes import run_episodes
        from eval.policies import load_policy

        rows, _ = run_episodes(load_policy(str(out)), "heldout", [7, 7], env_kwargs={"episode_duration_s": 0.3})
        assert rows[0] == rows[1]


@pytest.mark.parametrize(
    "args,message",
    [
        (["--algo", "dqn"], "--algo must be one of"),
        (["--features", "fsr_window,gps"], "--features must be"),
        (["--timesteps", "-1"], "--timesteps must be an integer >= 1"),
        (["--scenarios", "moon"], "--scenarios must be one or more of"),
        (["--scenarios", "train,train"], "without repeats"),
        (["--scenarios", "train,stress", "--n-envs", "1"], "--n-envs must be at least 2"),
        (["--hyperparams", "oops"], "--hyperparams takes KEY=VALUE"),
        # Refused by SB3 itself, found by building the model once before the folder exists.
        (["--hyperparams", "n_stepz=64"], "hyperparams of ppo: PPO.__init__() got an unexpected keyword argument 'n_stepz'"),
        (["--hyperparams", "learning_rate=abc"], "hyperparams of ppo: The learning rate schedule must be a float or a callable"),
        (["--hyperparams", "policy_kwargs={activation_fn: Foo}"], "policy_kwargs.activation_fn must name a torch.nn module"),
        (["--seed", str(2**31)], "--seed must be an integer in [0, 2147483647]"),
        (["--hyperparams", "normalize=maybe"], "hyperparams normalize must be true, false or a mapping of norm_obs, norm_reward, clip_obs, clip_reward, got 'maybe'"),
        (["--hyperparams", "policy_kwargs={net_arch: [-1]}"], "hyperparams of ppo: Trying to create tensor with negative dimension"),
        (["--timestepz", "5"], "error: unrecognized arguments: --timestepz 5 (see python -m train --help)"),
        (["--hyperparams", "n_envs=2.5"], "--n-envs must be an integer >= 1, got 2.5"),  # was truncated to 2
        (["--env-kwargs", "stress:excess_force_weight=0.25"], "--env-kwargs stress:KEY=VALUE names a set this run does not train on; --scenarios is train"),
        (["--scenarios", "train,stress", "--env-kwargs", "stress:scenario=train"], "--env-kwargs sets the environment's options; scenario is --scenarios"),
        (["--scenarios", "train,stress", "--env-kwargs", "stress:excess_force_weight=-1"], "env_kwargs: excess_force_weight"),
    ],
)
def test_bad_input_is_one_line_before_training(tmp_path, args, message):
    result = train(*args, "--out", tmp_path / "run")
    assert result.returncode == 2 and message in result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert not (tmp_path / "run").exists()


def test_help_lists_every_config_field_with_its_default():
    import dataclasses

    from train.config import TrainConfig

    result = subprocess.run([sys.executable, "-m", "train", "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    text = " ".join(result.stdout.split())  # as one line, whatever the wrapping
    for f in dataclasses.fields(TrainConfig):
        assert (f"--{f.name.replace('_', '-')} " if f.metadata["option"] else f" {f.name}: ") in text, f.name
    for shown in ("--timesteps TIMESTEPS environment steps", "(default: 100000 steps)", "(default: fsr_window,weight_fft,slip_dwt,grip_decline)", "(default: the hyperparameters' n_envs, else 1)", "normalize: VecNormalize: true normalises observations; a mapping of norm_obs, norm_reward"):
        assert shown in text


def test_a_refused_hyperparameter_leaves_no_folder_so_the_corrected_command_runs(tmp_path):
    assert train("--timesteps", 64, "--eval-freq", 0, "--out", tmp_path / "run", "--hyperparams", "n_stepz=64").returncode == 2
    fixed = train("--timesteps", 64, "--eval-freq", 0, "--out", tmp_path / "run", *FAST_PPO)
    assert fixed.returncode == 0, fixed.stderr


def test_unreadable_config_and_occupied_run_folder(tmp_path):
    bad = tmp_path / "bad.yml"
    bad.write_text("ProstheticGrasp-v1: [unclosed\n")
    result = train("--config", bad, "--out", tmp_path / "run")
    assert result.returncode == 2 and "is not valid YAML" in result.stderr
    ok = train("--timesteps", 64, "--eval-freq", 0, "--out", tmp_path / "done", *FAST_PPO)
    assert ok.returncode == 0, ok.stderr
    again = train("--timesteps", 64, "--out", tmp_path / "done", *FAST_PPO)
    assert again.returncode == 2 and "already holds a run" in again.stderr


def ctrl_c_stops_it():
    """A child's SIGINT as a terminal's: a shell that starts a job in the background (``make test
    &``) hands it SIGINT ignored, and Python then never raises KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def wait_for_checkpoint(run, proc, limit_s=240):
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        if (run / "checkpoints" / "LATEST").exists():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.2)
    return False


def test_a_killed_run_resumes_to_the_same_final_step_count(tmp_path):
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "train", "--no-progress", "--timesteps", 3840, "--eval-freq", 0, "--checkpoint-freq", 256, "--out", run, *FAST_PPO]
    proc = subprocess.Popen(list(map(str, cmd)), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert wait_for_checkpoint(run, proc), proc.communicate()[1].decode()[-2000:]
    proc.kill()
    proc.wait()
    killed_at = json.loads((run / "run.json").read_text())["steps"]
    assert 0 < killed_at < 3840
    result = train("--resume", run)
    assert result.returncode == 0, result.stderr
    record = json.loads((run / "run.json").read_text())
    assert record["status"] == "done" and record["steps"] == 3840 and record["resumed_from"] >= killed_at


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_keeps_the_last_checkpoint(tmp_path, stop):
    # SIGTERM is how kill and batch schedulers stop a job: it used to end the run unrecorded.
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "train", "--no-progress", "--timesteps", 100000, "--eval-freq", 0, "--checkpoint-freq", 256, "--out", run, *FAST_PPO]
    proc = subprocess.Popen(list(map(str, cmd)), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=ctrl_c_stops_it)
    assert wait_for_checkpoint(run, proc)
    proc.send_signal(stop)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "resume with" in stdout and "Traceback" not in stderr
    latest = run / "checkpoints" / (run / "checkpoints" / "LATEST").read_text()
    with zipfile.ZipFile(latest / "model.zip") as archive:
        assert archive.testzip() is None
    record = json.loads((run / "run.json").read_text())
    # The steps on disk, where a resume starts, not those trained since the checkpoint.
    assert record["status"] == "interrupted" and record["steps"] == int(latest.name.split("_")[1])


def test_same_seed_trains_the_same_model(tmp_path):
    # The zips' weights byte for byte, read without loading (no pickles decoded).
    weights = []
    for name in ("a", "b"):
        result = train("--timesteps", 256, "--eval-freq", 0, "--out", tmp_path / name, *FAST_PPO)
        assert result.returncode == 0, result.stderr
        with zipfile.ZipFile(tmp_path / name / "final_model.zip") as archive:
            weights.append({entry: archive.read(entry) for entry in ("policy.pth", "policy.optimizer.pth")})
    assert len(weights[0]["policy.pth"]) > 1000
    assert weights[0] == weights[1]


def test_resume_refuses_options_and_damaged_checkpoints_in_one_line_and_falls_back_when_one_is_gone(tmp_path):
    run = tmp_path / "run"
    assert train("--timesteps", 256, "--eval-freq", 0, "--checkpoint-freq", 64, "--out", run, *FAST_PPO).returncode == 0
    record = json.loads((run / "run.json").read_text())

    def refused(result, message):
        assert result.returncode == 2 and message in result.stderr, result.stderr
        assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
        assert json.loads((run / "run.json").read_text()) == record  # nothing about the run changed

    refused(train("--resume", run, "--timesteps", 5000), "drop --timesteps")
    refused(train("--resume", run, "--seed", 0, "--features=fsr_window"), "drop --features, --seed")  # typed, even at their defaults
    checkpoints = run / "checkpoints"
    latest = checkpoints / (checkpoints / "LATEST").read_text().strip()
    steps = sorted(p.name for p in checkpoints.glob("step_*"))
    assert latest.name == steps[-1] == "step_000000256" and len(steps) >= 2
    (latest / "model.zip").write_bytes(b"corrupt")
    refused(train("--resume", run), f"checkpoint {latest} cannot be loaded")
    # With the damaged folder deleted, LATEST names nothing: the resume takes the one before.
    shutil.rmtree(latest)
    resumed = train("--resume", run)
    assert resumed.returncode == 0, resumed.stderr
    after = json.loads((run / "run.json").read_text())
    # PPO trains whole rollouts (64 steps x 2 envs), so from step 192 it ends at 320.
    assert after["status"] == "done" and after["steps"] == 320 and after["resumed_from"] == int(steps[-2].split("_")[1]) == 192


def test_resume_of_an_empty_config_is_one_line(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "config.yml").write_text("")
    result = train("--resume", tmp_path / "run")
    assert result.returncode == 2 and "is not a run configuration" in result.stderr and "Traceback" not in result.stderr


def test_a_scenario_sets_env_kwargs_reach_its_environments_only(tmp_path):
    from train.__main__ import build_parser, config_from_args
    from train.run import make_vec_env

    args = build_parser().parse_args(["--scenarios", "train,stress", "--n-envs", "3", "--env-kwargs", "excess_force_weight=0.5", "stress:excess_force_weight=0.25", "stress:smooth_weight=0.1", "--out", str(tmp_path / "x")])
    config = config_from_args(args)
    assert config.env_kwargs == {"excess_force_weight": 0.5}
    assert config.scenario_env_kwargs == {"stress": {"excess_force_weight": 0.25, "smooth_weight": 0.1}}
    vec = make_vec_env(config, config.scenarios, config.n_envs, seed=0)
    weights = [(e.unwrapped.scenario_set.name, e.unwrapped.excess_force_weight, e.unwrapped.smooth_weight) for e in vec.envs]
    assert weights == [("train", 0.5, 0.5), ("stress", 0.25, 0.1), ("train", 0.5, 0.5)]
    # A run records them, and a resume builds the same environments from its config.yml.
    out = tmp_path / "run"
    result = train("--scenarios", "train,stress", "--timesteps", 64, "--eval-freq", 0, "--env-kwargs", "stress:excess_force_weight=0.25", "--out", out, *FAST_PPO)
    assert result.returncode == 0, result.stderr
    from train.run import load_run_config

    assert load_run_config(out).scenario_env_kwargs == {"stress": {"excess_force_weight": 0.25}}


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"scenario_env_kwargs": {"stress": {"scenario": "train"}}}, "env_kwargs must not set scenario: it is --scenarios"),
        ({"env_kwargs": {"feature_groups": ["load"]}}, "env_kwargs must not set feature_groups: it is --features"),
        ({"scenario_env_kwargs": {"stress": 0.25}}, "scenario_env_kwargs must map scenario sets to keyword arguments"),
        ({"env_kwargs": [1]}, "env_kwargs must be a mapping"),
    ],
)
def test_a_hand_edited_config_is_checked_as_the_command_line_is(changes, message):
    # --resume reads config.yml without the command line's checks.
    from train.config import ConfigError, TrainConfig

    with pytest.raises(ConfigError, match=message):
        TrainConfig(scenarios="train,stress", n_envs=2, **changes).validate()
