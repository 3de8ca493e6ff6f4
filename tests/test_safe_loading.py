"""No file of a policy or a run folder runs code when it is loaded.

Each test plants a pickle whose unpickling creates a marker file, in one kind of file that
``python -m eval`` or ``python -m train --resume`` reads, and checks that the command says
so in one line, exits non-zero where it cannot load, and that the marker was never written.
"""

import base64
import json
import pickle
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest


def run(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", *map(str, args)], capture_output=True, text=True, timeout=timeout)


class Payload:
    """Unpickling this calls ``open(marker, "w")``: the file appears if any code ran."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def payload_bytes(marker) -> bytes:
    return pickle.dumps(Payload(marker))


def poison_zip(path, marker, key):
    """Put the payload in the zip's ``data`` under ``key`` (a real entry or a new one)."""
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(members["data"])
    entry = dict(data.get(key) or {":type:": "<class 'object'>"})
    entry[":serialized:"] = base64.b64encode(payload_bytes(marker)).decode()
    data[key] = entry
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, content in members.items():
            archive.writestr(name, content)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A tiny PPO run and a tiny SAC run (it has a replay buffer), each with a checkpoint."""
    root = tmp_path_factory.mktemp("runs")
    common = ("--no-progress", "--eval-freq", 0, "--checkpoint-freq", 64)
    ppo = run("train", "--out", root / "ppo", "--timesteps", 128, *common, "--hyperparams", "n_steps=64", "batch_size=32")
    sac = run("train", "--algo", "sac", "--out", root / "sac", "--timesteps", 128, *common, "--hyperparams", "learning_starts=32", "buffer_size=300")
    assert ppo.returncode == 0 and sac.returncode == 0, ppo.stderr + sac.stderr
    assert not list(root.rglob("*.pkl"))  # nothing prosgrasp writes is a pickle
    return root


def copy_run(runs, name, tmp_path):
    target = tmp_path / name
    shutil.copytree(runs / name, target)
    return target


def checkpoint_of(run_dir):
    return run_dir / "checkpoints" / (run_dir / "checkpoints" / "LATEST").read_text().strip()


def evaluate(policy, tmp_path, *extra):
    return run("eval", "--policy", policy, "--episodes", 1, "--out", tmp_path / "eval", "--no-figures", "--no-progress", *extra)


def one_line(stderr: str) -> str:
    lines = [line for line in stderr.strip().splitlines() if line]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def test_a_pickle_in_a_model_zips_data_is_never_decoded(runs, tmp_path):
    model = copy_run(runs, "ppo", tmp_path)
    marker = tmp_path / "ran"
    # In an entry prosgrasp rebuilds from the environment: the blob is skipped, the model runs.
    poison_zip(model / "final_model.zip", marker, "observation_space")
    ok = evaluate(model, tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert not marker.exists()
    # In an entry it does not know: the model is refused.
    poison_zip(model / "final_model.zip", marker, "payload")
    refused = evaluate(model, tmp_path / "second")
    assert refused.returncode == 1 and "'payload' is a pickle that prosgrasp does not rebuild" in one_line(refused.stderr)
    assert not marker.exists()


def test_pickled_vecnormalize_statistics_are_refused_without_trust_pickle(runs, tmp_path):
    model = copy_run(runs, "ppo", tmp_path)
    marker = tmp_path / "ran"
    # A pickle under the .npz name: numpy refuses it (allow_pickle=False).
    (model / "vecnormalize.npz").write_bytes(payload_bytes(marker))
    disguised = evaluate(model, tmp_path)
    assert disguised.returncode == 1 and "vecnormalize.npz" in one_line(disguised.stderr)
    # An .npz whose array is an object array (itself a pickle).
    np.savez(model / "vecnormalize.npz", obs_rms_mean=np.array([Payload(marker)], dtype=object))
    objects = evaluate(model, tmp_path / "b")
    assert objects.returncode == 1 and "pickled object array" in one_line(objects.stderr)
    # The .pkl an older prosgrasp wrote, alone: only --trust-pickle would read it.
    (model / "vecnormalize.npz").unlink()
    (model / "vecnormalize.pkl").write_bytes(payload_bytes(marker))
    legacy = evaluate(model, tmp_path / "c")
    assert legacy.returncode == 1 and "pass --trust-pickle if its source is trusted" in one_line(legacy.stderr)
    assert not marker.exists()


def test_a_checkpoint_with_a_poisoned_model_or_statistics_is_not_resumed(runs, tmp_path):
    marker = tmp_path / "ran"
    model = copy_run(runs, "ppo", tmp_path)
    poison_zip(checkpoint_of(model) / "model.zip", marker, "payload")
    _interrupted(model)
    zipped = run("train", "--resume", model, "--no-progress")
    assert zipped.returncode == 2 and "cannot be loaded" in one_line(zipped.stderr)
    stats = copy_run(runs, "sac", tmp_path)
    (checkpoint_of(stats) / "vecnormalize.npz").write_bytes(payload_bytes(marker))
    _interrupted(stats)
    normalised = run("train", "--resume", stats, "--no-progress")
    assert normalised.returncode == 2 and "vecnormalize.npz" in one_line(normalised.stderr)
    assert not marker.exists()


def test_a_pickled_rng_state_or_replay_buffer_is_not_resumed(runs, tmp_path):
    marker = tmp_path / "ran"
    rng = copy_run(runs, "sac", tmp_path)
    checkpoint = checkpoint_of(rng)
    (checkpoint / "rng.json").unlink()
    (checkpoint / "rng.pkl").write_bytes(payload_bytes(marker))  # what prosgrasp before 0.3 wrote
    _interrupted(rng)
    old = run("train", "--resume", rng, "--no-progress")
    assert old.returncode == 2 and "pickled rng.pkl" in one_line(old.stderr)
    buffer = copy_run(runs, "sac", tmp_path / ("a_long_folder_name_" * 8))  # a long path keeps the file's name
    (checkpoint_of(buffer) / "replay_buffer.npz").write_bytes(payload_bytes(marker))
    _interrupted(buffer)
    replay = run("train", "--resume", buffer, "--no-progress")
    assert replay.returncode == 2 and "(UnsafeFileError: replay_buffer.npz holds a pickled object array" in one_line(replay.stderr)
    assert not marker.exists()


def _interrupted(run_dir):
    # Make the finished run look cut short, so that --resume loads its checkpoint.
    config = run_dir / "config.yml"
    config.write_text(config.read_text().replace("timesteps: 128", "timesteps: 256"))


def test_schedules_are_rebuilt_from_their_plain_text():
    from train.model_files import UnsafeFileError, _schedule

    float_linear = {":type:": "<class 'stable_baselines3.common.utils.FloatSchedule'>", "value_schedule": "LinearSchedule(start=0.001, end=0.0, end_fraction=0.5)"}
    assert _schedule(float_linear)(0.75) == pytest.approx(0.0005)  # a quarter of the way, half of it done
    constant = {":type:": "<class 'stable_baselines3.common.utils.ConstantSchedule'>", "val": 0.0003}
    assert _schedule(constant)(0.1) == pytest.approx(0.0003)
    zoo = {":type:": "<class 'rl_zoo3.utils.SimpleLinearSchedule'>", "initial_value": 0.002}
    assert _schedule(zoo)(0.25) == pytest.approx(0.0005)  # rl_zoo3's: progress_remaining x initial
    assert _schedule({":type:": "<class 'my.Schedule'>", "val": 1.0}) is None
    with pytest.raises(UnsafeFileError, match="pickled schedule other than"):
        from stable_baselines3 import PPO

        from train.model_files import custom_objects

        custom_objects(PPO, {"clip_range": {":type:": "<class 'my.Schedule'>", ":serialized:": "AA=="}})
