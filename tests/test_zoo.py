"""The hyperparameter files load in rl_zoo3 unchanged: its own training script trains PPO, SAC
and TD3 from them for a few hundred steps and saves the model.

``train_zoo_run`` (a helper) and ``zoo_ppo_run`` (a session-scoped fixture: a PPO run trained
by rl_zoo3 into a temporary folder) are for other tests to reuse, e.g. an evaluator test::

    from test_zoo import zoo_ppo_run  # noqa: F401  (pytest finds the fixture by its name)

    def test_eval_reads_a_zoo_run(zoo_ppo_run): ...
"""

import csv
import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from envs import ENV_ID

ROOT = Path(__file__).resolve().parents[1]
HYPERPARAMS = ROOT / "train" / "hyperparams"
ZOO_ENV_NAME = ENV_ID.replace("/", "-")  # rl_zoo3 names its files after the id, "/" as "-"
# Overrides that keep a zoo run to a few hundred steps; the files' values otherwise.
SMALL = {"ppo": ["n_steps:64", "batch_size:32"], "sac": ["learning_starts:100"], "td3": ["learning_starts:100"]}


def train_zoo_run(algo: str, log_folder: Path, *, steps: int = 300, hyperparams: list[str] | None = None, timeout: float = 300) -> Path:
    """Train ``algo`` with ``python -m rl_zoo3.train`` from ``train/hyperparams/<algo>.yml``
    into ``log_folder`` (no evaluation, seed 0, CPU) and return its run folder,
    ``<log_folder>/<algo>/prosgrasp-ProstheticGrasp-v1_1``; fails the test unless the zoo exits 0
    and saved its model there.  ``hyperparams``: the zoo's ``key:value`` overrides (default
    ``SMALL[algo]``)."""
    overrides = SMALL.get(algo, []) if hyperparams is None else hyperparams
    cmd = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", ENV_ID, "--gym-packages", "envs",
        "-conf", str(HYPERPARAMS / f"{algo}.yml"), "-n", str(steps), "-f", str(log_folder),
        "--eval-freq", "-1", "--seed", "0", "--device", "cpu", "--num-threads", "1", "--verbose", "0",
    ]
    if overrides:
        cmd += ["--hyperparams", *overrides]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT, env={**os.environ, "MUJOCO_GL": "egl"})
    assert result.returncode == 0, (result.stdout[-1500:], result.stderr[-3000:])
    runs = sorted((log_folder / algo).glob(f"{ZOO_ENV_NAME}_*"))
    assert len(runs) == 1, runs
    assert (runs[0] / f"{ZOO_ENV_NAME}.zip").is_file(), sorted(p.name for p in runs[0].iterdir())
    return runs[0]


@pytest.fixture(scope="session")
def zoo_ppo_run(tmp_path_factory) -> Path:
    """A PPO run folder that rl_zoo3 trained (300 steps, seed 0) from ``train/hyperparams/ppo.yml``."""
    return train_zoo_run("ppo", tmp_path_factory.mktemp("zoo"))


def test_rl_zoo3_trains_ppo_from_the_hyperparameter_file(zoo_ppo_run):
    from stable_baselines3 import PPO

    assert (zoo_ppo_run / ZOO_ENV_NAME / "vecnormalize.pkl").is_file()  # normalize: true
    saved = (zoo_ppo_run / ZOO_ENV_NAME / "config.yml").read_text()
    assert "n_timesteps" in saved and "activation_fn" not in saved
    model = PPO.load(zoo_ppo_run / f"{ZOO_ENV_NAME}.zip", device="cpu")
    assert model.num_timesteps >= 300 and model.policy.net_arch == [64, 64]
    assert model.policy.activation_fn.__name__ == "Tanh"  # SB3's default, which the file leaves alone


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_rl_zoo3_trains_the_off_policy_algorithms_from_their_files(tmp_path, algo):
    run = train_zoo_run(algo, tmp_path)
    from train.algos import algo_class

    model = algo_class(algo).load(run / f"{ZOO_ENV_NAME}.zip", device="cpu")
    assert model.num_timesteps == 300
    if algo == "td3":  # the file's noise_type/noise_std reached the model as action noise
        assert model.action_noise is not None and float(model.action_noise._sigma[0]) == pytest.approx(0.1)


def test_every_hyperparameter_file_is_plain_and_zoo_shaped():
    """What rl_zoo3 needs of every file, the three above included: n_timesteps (it deletes the
    key unconditionally), no string it would call (activation_fn), noise as noise_type/noise_std."""
    from train.config import TrainConfig

    default_budget = next(f.default for f in dataclasses.fields(TrainConfig) if f.name == "timesteps")
    files = sorted(HYPERPARAMS.glob("*.yml"))
    assert len(files) == 6
    for path in files:
        entry = yaml.safe_load(path.read_text())[ENV_ID]
        assert entry["n_timesteps"] == default_budget, path.name
        assert "activation_fn" not in (entry.get("policy_kwargs") or {}), path.name
        assert "action_noise" not in entry, path.name
        assert not any(isinstance(v, str) for v in (entry.get("policy_kwargs") or {}).values()), path.name  # the zoo would eval or call it


def test_python_m_train_ignores_n_timesteps_and_resolves_the_zoo_noise(tmp_path):
    """n_timesteps is rl_zoo3's budget: python -m train takes --timesteps (one way each)."""
    from train.__main__ import build_parser, config_from_args

    config = config_from_args(build_parser().parse_args(["--algo", "td3", "--out", str(tmp_path / "x")]))
    assert config.timesteps == 100_000 and "n_timesteps" not in config.hyperparams
    assert config.hyperparams["action_noise"] == {"type": "normal", "sigma": 0.1}
    assert "noise_type" not in config.hyperparams and "noise_std" not in config.hyperparams
    other = tmp_path / "td3.yml"
    entry = yaml.safe_load((HYPERPARAMS / "td3.yml").read_text())
    entry[ENV_ID]["n_timesteps"] = 5
    other.write_text(yaml.safe_dump(entry))
    config = config_from_args(build_parser().parse_args(["--algo", "td3", "--config", str(other), "--timesteps", "64", "--out", str(tmp_path / "y")]))
    assert config.timesteps == 64
    # The resolved noise is what config.yml records, and a resume reads it back unchanged.
    from train.config import TrainConfig

    again = TrainConfig.from_dict(yaml.safe_load(yaml.safe_dump(config.to_dict()))).validate()
    assert again.hyperparams == config.hyperparams


def test_the_evaluator_benchmarks_a_zoo_run_against_the_controller(zoo_ppo_run, tmp_path):
    def evaluate(out, *extra):
        cmd = [sys.executable, "-m", "eval", "--policy", str(zoo_ppo_run), "--policy", "rule-based", "--episodes", "2", "--out", str(out), "--no-figures", "--no-progress", *extra]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env={**os.environ, "MUJOCO_GL": "egl"})

    # Its statistics are rl_zoo3's pickled vecnormalize.pkl: read only when the user vouches for it.
    refused = evaluate(tmp_path / "refused")
    assert refused.returncode == 1 and "pass --trust-pickle" in refused.stderr and len(refused.stderr.strip().splitlines()) == 1
    trusted = evaluate(tmp_path / "trusted", "--trust-pickle")
    assert trusted.returncode == 0, trusted.stderr
    with (tmp_path / "trusted" / "summary.csv").open() as fh:
        assert [row["policy"] for row in csv.DictReader(fh)] == [str(zoo_ppo_run), "rule-based"]
    assert (tmp_path / "trusted" / "paired.csv").is_file() and (tmp_path / "trusted" / "report.md").is_file()
