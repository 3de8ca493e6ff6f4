"""``python -m train --init-from``: a run that starts from another run's model and statistics,
run for real with tiny budgets, against the source's own files."""

import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest
import torch
import yaml

FAST_PPO = ["--hyperparams", "n_steps=64", "batch_size=32", "n_epochs=2"]
# So small a step that the fine-tune's weights stay the source's to well below a fresh model's spread.
TINY_STEP = "learning_rate=0.000000001"


def train(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "train", "--no-progress", *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    out = tmp_path_factory.mktemp("init") / "source"
    result = train("--timesteps", 128, "--eval-freq", 0, "--out", out, *FAST_PPO)
    assert result.returncode == 0, result.stderr
    return out


def weights(run):
    from stable_baselines3 import PPO

    return {k: v.clone() for k, v in PPO.load(run / "final_model.zip", device="cpu").policy.state_dict().items()}


def counts(run):
    with np.load(run / "vecnormalize.npz") as npz:
        return float(npz["obs_rms_count"]), npz["obs_rms_mean"].copy()


def test_a_run_starts_from_the_source_model_and_statistics(source, tmp_path):
    tuned, fresh = tmp_path / "tuned", tmp_path / "fresh"
    for out, extra in ((tuned, ["--init-from", source]), (fresh, [])):
        result = train("--timesteps", 64, "--eval-freq", 0, "--seed", 5, "--out", out, *extra, *FAST_PPO, TINY_STEP)
        assert result.returncode == 0, result.stderr
    src, tuned_w, fresh_w = weights(source), weights(tuned), weights(fresh)
    assert max((tuned_w[k] - src[k]).abs().max().item() for k in src) < 1e-5
    assert max((fresh_w[k] - src[k]).abs().max().item() for k in src) > 1e-2  # seed 5's own start is far away
    # The statistics go on from the source's: its count plus what the fine-tune's 64 steps added.
    (src_count, _), (tuned_count, tuned_mean), (fresh_count, fresh_mean) = counts(source), counts(tuned), counts(fresh)
    assert tuned_count == pytest.approx(src_count + fresh_count - 1e-4)  # VecNormalize counts from 1e-4
    assert not np.allclose(tuned_mean, fresh_mean)
    config = yaml.safe_load((tuned / "config.yml").read_text())
    assert config["init_from"] == str(source) and yaml.safe_load((fresh / "config.yml").read_text())["init_from"] == ""
    record = json.loads((tuned / "run.json").read_text())["init_from"]
    assert record == {"path": str((source / "final_model.zip").resolve()), "model_sha256": hashlib.sha256((source / "final_model.zip").read_bytes()).hexdigest()}


def test_a_resume_before_the_first_checkpoint_starts_from_the_source_again(source, tmp_path):
    import shutil

    out = tmp_path / "tuned"
    result = train("--timesteps", 64, "--eval-freq", 0, "--seed", 5, "--init-from", source, "--out", out, *FAST_PPO, TINY_STEP)
    assert result.returncode == 0, result.stderr
    shutil.rmtree(out / "checkpoints")  # as if killed before its first checkpoint
    for name in ("final_model.zip", "vecnormalize.npz"):
        (out / name).unlink()
    resumed = train("--resume", out)
    assert resumed.returncode == 0, resumed.stderr
    src, tuned_w = weights(source), weights(out)
    assert max((tuned_w[k] - src[k]).abs().max().item() for k in src) < 1e-5


def test_the_fine_tune_takes_its_own_hyperparameters(source, tmp_path):
    # A learning rate far larger than the source's moves the weights: the new run's settings apply.
    out = tmp_path / "fast"
    result = train("--timesteps", 64, "--eval-freq", 0, "--init-from", source, "--out", out, *FAST_PPO, "learning_rate=0.05")
    assert result.returncode == 0, result.stderr
    src, moved = weights(source), weights(out)
    assert max((moved[k] - src[k]).abs().max().item() for k in src) > 1e-3
    assert all(torch.isfinite(v).all() for v in moved.values())


@pytest.mark.parametrize(
    "extra,message",
    [
        (["--features", "fsr_window"], "was trained with features ('fsr_window', 'weight_fft', 'slip_dwt', 'grip_decline'), not ('fsr_window',): pass the same options"),
        (["--algo", "sac", "--hyperparams", "learning_starts=50", "batch_size=32"], "was trained with algo 'ppo', not 'sac'"),
        (["--hyperparams", "n_steps=64", "batch_size=32", "policy_kwargs={net_arch: [8]}"], "its network does not fit this run's hyperparams"),
    ],
)
def test_a_source_that_observes_or_acts_otherwise_is_refused_before_the_folder_exists(source, tmp_path, extra, message):
    out = tmp_path / "bad"
    result = train("--timesteps", 64, "--init-from", source, "--out", out, *extra)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr and not out.exists()


def test_a_folder_without_a_finished_run_is_refused(tmp_path):
    result = train("--timesteps", 64, "--init-from", tmp_path / "nothing", "--out", tmp_path / "bad")
    assert result.returncode == 2
    assert result.stderr == f"error: --init-from {tmp_path / 'nothing'} holds no final_model.zip: pass a finished python -m train run folder\n"
