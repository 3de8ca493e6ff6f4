"""The repository's housekeeping: which packages import MuJoCo, and what git tracks."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SIMULATOR_MODULES = ("mujoco", "numba")


def imported_packages(*args: str) -> tuple[subprocess.CompletedProcess, set[str]]:
    """Run ``python ARGS`` in a fresh interpreter; its result and the top-level packages it
    imported (from ``-X importtime``, which lists every module on first import)."""
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    result = subprocess.run([sys.executable, "-X", "importtime", *args], capture_output=True, text=True, timeout=120, cwd=ROOT, env=env)
    names = {line.rsplit("|", 1)[1].strip().split(".")[0] for line in result.stderr.splitlines() if line.startswith("import time:")}
    return result, names


@pytest.mark.parametrize(
    "args",
    [
        ("-c", "import features"),
        ("-c", "import envs"),
        ("-c", "import envs.cli"),
        ("-m", "features", "--help"),
        ("-m", "features", "analyze", "--help"),
    ],
    ids=" ".join,
)
def test_features_and_the_cli_helpers_import_no_simulator(args):
    # features/ runs on recordings, and envs/__init__.py loads the simulator on first use only.
    result, names = imported_packages(*args)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "features" in names or "envs" in names  # the listing worked
    assert not names & set(SIMULATOR_MODULES), f"python {' '.join(args)} imports {sorted(names & set(SIMULATOR_MODULES))}"


def test_the_simulator_loads_on_first_use_and_the_env_is_registered():
    code = (
        "import sys, envs, gymnasium as gym\n"
        "assert envs.ENV_ID in gym.registry and 'mujoco' not in sys.modules\n"
        "from envs import simulate_trial, CupParameters\n"
        "assert 'mujoco' in sys.modules and envs.simulate_trial is simulate_trial\n"
        "print(type(gym.make(envs.ENV_ID).unwrapped).__name__)\n"
    )
    result, _ = imported_packages("-c", code)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "ProstheticGraspEnv"


def test_every_name_envs_exports_resolves():
    import envs

    assert set(envs.__all__) <= set(dir(envs))
    assert [name for name in envs.__all__ if getattr(envs, name, None) is None] == []


def test_an_unknown_name_is_an_attribute_error_and_submodules_still_import():
    import envs

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        envs.nope  # noqa: B018
    from envs import interface  # a submodule, not one of the lazy names

    assert interface.__name__ == "envs.interface"


# --- what git tracks ---------------------------------------------------------------------

needs_git = pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(), reason="needs git and the repository's .git")


def tracked(*paths: str) -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z", "--", *paths], capture_output=True, text=True, cwd=ROOT, timeout=60, check=True)
    return [name for name in out.stdout.split("\0") if name]


@needs_git
def test_no_cache_files_are_tracked():
    caches = [name for name in tracked() if "__pycache__" in name.split("/") or name.endswith((".pyc", ".nbc", ".nbi"))]
    assert not caches, f"tracked caches (git rm --cached them): {caches[:10]}"


@needs_git
def test_results_holds_no_scripts():
    scripts = [name for name in tracked("results") if name.endswith(".py")]
    assert not scripts, f"scripts under results/: {scripts}"


@needs_git
def test_no_tracked_module_edits_sys_path():
    pattern = re.compile(r"\bsys\.path\.(insert|append)\b")
    offenders = []
    for name in tracked("*.py"):
        path = ROOT / name
        if path.is_file() and pattern.search(path.read_text(errors="replace")):
            offenders.append(name)
    assert not offenders, f"edit sys.path (import the package instead): {offenders}"
