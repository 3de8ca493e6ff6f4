"""The default job's benchmark, run for real on a tiny trained run: same seeds, both policies, a table."""

import csv
import json
import subprocess
import sys

import pytest
import yaml


def run(*args, timeout=600, cwd=None):
    return subprocess.run([sys.executable, "-m", *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=cwd)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "tiny"
    result = run("train", "--no-progress", "--timesteps", 128, "--eval-freq", 0, "--out", out, "--hyperparams", "n_steps=64", "batch_size=32")
    assert result.returncode == 0, result.stderr
    return out


def test_benchmark_runs_the_three_policies_on_the_same_scenarios(tiny_run, tmp_path):
    result = run("train.default_job", "--policy", tiny_run, "--episodes", 3, "--out", tmp_path)
    assert result.returncode == 0, result.stderr
    for shown in ("rule-based", "zero", "lost", "grip/holding", "grip change N"):
        assert shown in result.stdout, shown
    with (tmp_path / "benchmark_heldout" / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 9
    by_policy = {}
    for r in rows:
        by_policy.setdefault(r["policy"], []).append((r["scenario_seed"], r["material"], r["mass_kg"]))
    seeds = list(by_policy.values())
    assert len(seeds) == 3 and [s[:2] for s in seeds[0]] == [s[:2] for s in seeds[1]] == [s[:2] for s in seeds[2]]  # paired
    summary = json.loads((tmp_path / "benchmark_heldout" / "summary.json").read_text())
    assert summary["meta"]["episodes"] == 3 and set(summary["policies"]) == set(by_policy)
    assert (tmp_path / "benchmark_heldout" / "report.md").exists()


@pytest.mark.parametrize("breakage,message", [("missing", "no such model file"), ("corrupt", "is not a loadable"), ("no_stats", "observation statistics")])
def test_broken_policies_are_one_line_errors(tiny_run, tmp_path, breakage, message):
    import shutil

    broken = tmp_path / "broken"
    shutil.copytree(tiny_run, broken)
    if breakage == "missing":
        (broken / "final_model.zip").unlink()
    elif breakage == "corrupt":
        (broken / "final_model.zip").write_bytes(b"not a zip")
    else:
        (broken / "vecnormalize.npz").unlink()
    result = run("train.default_job", "--policy", broken, "--episodes", 1, "--out", tmp_path / "out")
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "out").exists()  # refused before the benchmark


def test_the_default_job_trains_without_the_periodic_evaluation_and_benchmarks_the_final_model(tmp_path):
    out = tmp_path / "default"
    result = run("train.default_job", "--timesteps", 64, "--episodes", 1, "--out", out)
    assert result.returncode == 0, result.stderr
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["eval_freq"] == 0 and config["scenarios"] == "train,stress" and config["seed"] == 1
    assert config["features"][-2:] == ["load", "stiffness"] and config["env_kwargs"] == {"excess_force_weight": 0.5}
    assert config["scenario_env_kwargs"] == {"stress": {"excess_force_weight": 0.25}}
    assert (out / "final_model.zip").exists() and not (out / "best_model.zip").exists()
    summary = json.loads((out / "benchmark_heldout" / "summary.json").read_text())
    assert summary["meta"]["policies"][0] == str(out)
    longer = run("train.default_job", "--timesteps", 999, "--episodes", 1, "--out", out)
    assert longer.returncode == 2 and longer.stderr == f"error: --out {out} holds a run of 64 steps; pass --timesteps 64 to continue or benchmark it, or another --out\n"


def test_a_budget_or_run_that_disagrees_with_the_default_job_is_refused(tiny_run, tmp_path):
    both = run("train.default_job", "--policy", tiny_run, "--timesteps", 5000, "--out", tmp_path / "a")
    assert both.returncode == 2 and "--policy skips training: drop one of them" in both.stderr
    # tiny_run trained on `train` with the plain options and its own rollout size: not the default job's run, kept.
    other = run("train.default_job", "--timesteps", 128, "--episodes", 1, "--out", tiny_run)
    assert other.returncode == 2 and f"--out {tiny_run} holds a run that is not the default job's (its config.yml differs in features, scenarios, seed, env_kwargs, scenario_env_kwargs, hyperparams)" in other.stderr
    assert "Traceback" not in both.stderr + other.stderr and not (tiny_run / "benchmark_heldout").exists()


def test_the_gentle_job_trains_ppo_on_the_load_ratio_rule(tmp_path):
    out = tmp_path / "gentle"
    result = run("train.default_job", "--job", "gentle", "--timesteps", 64, "--episodes", 1, "--out", out)
    assert result.returncode == 0, result.stderr
    config = yaml.safe_load((out / "config.yml").read_text())
    assert config["base_policy"] == "load-ratio" and config["seed"] == 3 and config["scenarios"] == "train,stress"
    assert config["env_kwargs"] == {} and config["scenario_env_kwargs"] == {} and config["eval_freq"] == 0
    # The default job refuses the gentle job's run rather than benchmark it as its own.
    other = run("train.default_job", "--timesteps", 64, "--episodes", 1, "--out", out)
    assert other.returncode == 2 and "holds a run that is not the default job's (its config.yml differs in base_policy, seed, env_kwargs, scenario_env_kwargs)" in other.stderr
    both = run("train.default_job", "--job", "gentle", "--policy", "zero", "--out", tmp_path / "b")
    assert both.returncode == 2 and both.stderr == "error: --job picks what to train, and --policy skips training: drop one of them\n"


@pytest.mark.parametrize("name,folder", [("pretrained", "ppo_default"), ("pretrained-gentle", "ppo_gentle")])
def test_each_shipped_policy_is_what_its_job_trains_and_runs(tmp_path, name, folder):
    from pathlib import Path

    from eval.policies import PRETRAINED_FOLDERS, pretrained_dir
    from train.__main__ import build_parser, config_from_args
    from train.config import TrainConfig
    from train.default_job import DEFAULT_TIMESTEPS, JOBS

    shipped = Path(__file__).resolve().parents[1] / "agents" / "pretrained" / folder
    assert pretrained_dir(name).resolve() == shipped.resolve()  # the name reads this folder
    assert sorted(PRETRAINED_FOLDERS.values()) == sorted(f"ppo_{job}" for job in JOBS)  # one shipped folder per job
    for file in ("final_model.zip", "vecnormalize.npz", "config.yml", "run.json", "COMMAND.md"):
        assert (shipped / file).exists(), file
    job = JOBS[folder.removeprefix("ppo_")]
    wanted = config_from_args(build_parser().parse_args(job.train_args(DEFAULT_TIMESTEPS, tmp_path / "run")))
    assert TrainConfig.from_dict(yaml.safe_load((shipped / "config.yml").read_text())) == wanted
    result = run("train.default_job", "--policy", name, "--episodes", 2, "--out", tmp_path / "bench")
    assert result.returncode == 0, result.stderr
    assert "rule-based" in result.stdout and name in result.stdout


def test_a_benchmark_of_its_own_goes_to_its_own_folder_and_keeps_it(tmp_path):
    first = run("train.default_job", "--policy", "zero", "--episodes", 1, cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    report = tmp_path / "runs" / "benchmark_zero" / "benchmark_heldout" / "report.md"
    assert report.is_file() and not (tmp_path / "runs" / "default").exists()  # never the training run's folder
    before = report.read_text()
    other = run("train.default_job", "--policy", "rule-based", "--episodes", 1, "--out", "runs/benchmark_zero", cwd=tmp_path)
    assert other.returncode == 2 and "holds another run" in other.stderr and len(other.stderr.strip().splitlines()) == 1
    assert report.read_text() == before
