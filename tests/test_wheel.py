"""The wheel, installed: build it, install it in a fresh virtual environment and run the
environment, the shipped policy and the papers' experiments from outside the repository.

The wheel is built from a copy of the sources (pyproject.toml, README.md and the packages), so
that setuptools' build/ and egg-info never land in the checkout and no stale build/lib can slip
into the wheel. The fresh environment gets the test interpreter's third-party packages through a
plain path in a ``.pth`` file: Python appends that folder to ``sys.path`` but does not read the
``.pth`` files inside it, so the checkout's editable install (``__editable__*``) is not loaded and
``envs``, ``agents``, ... come from the wheel alone (asserted below). Installing torch, MuJoCo and
the rest afresh would take minutes; their versions are not what this test is about.
"""

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("envs", "features", "agents", "train", "eval")  # the top-level names, fixed by the design
# Data the commands below read from inside the packages; every file in these folders ships.
DATA_FOLDERS = ("agents/pretrained/ppo_default", "agents/pretrained/ppo_gentle", "envs/assets", "eval/paper_tables", "train/hyperparams", "train/sweeps")
SKIP = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")


def run(cmd, cwd, env, timeout=300):
    result = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, f"{' '.join(map(str, cmd))} exited {result.returncode}\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result.stdout


def build_wheel(tmp: Path) -> Path:
    src = tmp / "src"
    src.mkdir()
    for name in PACKAGES:
        shutil.copytree(REPO / name, src / name, ignore=SKIP)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, src / name)
    try:  # setuptools beside pytest (Python 3.11's venv has it): no download, a couple of seconds
        import setuptools  # noqa: F401

        isolation = ["--no-build-isolation"]
    except ImportError:
        isolation = []
    run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", *isolation, "-w", tmp / "dist", src], cwd=tmp, env=os.environ.copy())
    (wheel,) = (tmp / "dist").glob("prosgrasp-*.whl")
    return wheel


def fresh_venv(tmp: Path, wheel: Path) -> Path:
    venv = tmp / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp, env=os.environ.copy())
    python = venv / "bin" / "python"
    # The wheel first, while the fresh environment sees nothing else: pip then cannot mistake the
    # checkout's editable prosgrasp for one to upgrade.
    run([sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", "--no-index", wheel], cwd=tmp, env=os.environ.copy())
    purelib = Path(run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], cwd=tmp, env=os.environ.copy()).strip())
    ours = dict.fromkeys(sysconfig.get_paths()[key] for key in ("purelib", "platlib"))
    (purelib / "_prosgrasp_test_dependencies.pth").write_text("".join(f"{path}\n" for path in ours))
    return python


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    wheel = build_wheel(tmp)
    python = fresh_venv(tmp, wheel)
    work = tmp / "work"  # outside the repository: nothing is imported from the checkout
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env.update(MUJOCO_GL="egl", PYTHONNOUSERSITE="1")
    return wheel, python, work, env


def test_the_wheel_holds_the_packages_and_their_data(installed):
    wheel, _, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {f"agents/pretrained/{name}/{file}" for name in ("ppo_default", "ppo_gentle") for file in ("final_model.zip", "vecnormalize.npz")} <= names
    for folder in DATA_FOLDERS:
        files = [p.relative_to(REPO).as_posix() for p in sorted((REPO / folder).iterdir()) if p.is_file()]
        assert files, folder
        assert not set(files) - names, f"missing from the wheel: {sorted(set(files) - names)}"
    assert {n.split("/")[0] for n in names if not n.startswith("prosgrasp-")} == set(PACKAGES)


def test_the_installed_wheel_runs_outside_the_repository(installed):
    _, python, work, env = installed
    site = Path(python).parent.parent
    out = run([python, "-c", (
        "import gymnasium as gym, envs, agents, eval\n"
        "from eval.policies import pretrained_dir\n"
        "for m in (envs, agents, eval): print(m.__file__)\n"
        "print(pretrained_dir() / 'final_model.zip', pretrained_dir('pretrained-gentle') / 'final_model.zip')\n"
        "env = gym.make('envs:prosgrasp/ProstheticGrasp-v1'); env.reset(seed=0); print(env.spec.id)\n"
    )], cwd=work, env=env)  # fmt: skip
    *files, policy, gentle, env_id = out.split()
    assert env_id == "prosgrasp/ProstheticGrasp-v1" and Path(gentle).parent.name == "ppo_gentle"
    for path in (*files, policy, gentle):  # the wheel's copies, not the checkout's (no editable finder)
        assert Path(path).is_relative_to(site) and Path(path).is_file(), path
    assert (site / "bin" / "prosgrasp-eval").is_file()

    out = run([python, "-m", "eval", "--policy", "pretrained", "--policy", "rule-based", "--episodes", 10, "--out", work / "eval", "--no-progress"], cwd=work, env=env)
    assert any(line.startswith("pretrained ") for line in out.splitlines()), out
    assert "`pretrained`" in (work / "eval" / "report.md").read_text()

    run([python, "-m", "eval.paper", "--quick", "--out", work / "paper"], cwd=work, env=env)
    assert (work / "paper" / "report.md").is_file()
