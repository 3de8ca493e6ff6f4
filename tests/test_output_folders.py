"""Output folders that two commands cannot mix and that never land in the wrong place.

Real commands in subprocesses: two evaluations on one ``--out`` at once, and each ``--out``
that must be refused in one line (exit 2) with the folder left as it was.
"""

import csv
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from envs.cli import LOCK_NAME, OutputFolder, write_json_atomic

REPO = Path(__file__).resolve().parents[1]


def run(*args, cwd=None, timeout=600):
    return subprocess.run([sys.executable, "-m", *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=cwd)


def one_line(result) -> str:
    lines = [line for line in result.stderr.strip().splitlines() if line]
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


def test_a_second_evaluation_on_a_running_ones_out_is_refused(tmp_path):
    out = tmp_path / "out"
    eval_args = ("eval", "--policy", "rule-based", "--episodes", 12, "--out", out, "--no-figures", "--no-progress")
    first = subprocess.Popen([sys.executable, "-m", *map(str, eval_args), "--seed", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (out / "run.json").is_file() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert json.loads((out / "run.json").read_text())["status"] == "running"  # written at the start
    same = run(*eval_args, "--seed", 0)  # the same command: it would rerun, but the first holds the lock
    other = run(*eval_args, "--seed", 500)  # another run's seeds
    _, err = first.communicate(timeout=600)
    assert first.returncode == 0, err
    assert same.returncode == 2 and "is in use by another running command" in one_line(same)
    assert other.returncode == 2 and "other first_seed" in one_line(other)
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "done" and record["first_seed"] == 0
    with (out / "episodes.csv").open() as fh:
        assert [int(row["scenario_seed"]) for row in csv.DictReader(fh)] == list(range(12))  # the first run's rows only
    assert not [p.name for p in out.rglob("*.tmp")]


@pytest.mark.parametrize(
    "out,message",
    [
        ("", "not the working folder"),
        (str(REPO), "is the repository's root"),
        (str(REPO / "envs" / "new"), "inside the source folder envs/"),
        ("x" * 300, "longer than 255 bytes"),
    ],
)
def test_an_out_that_would_misplace_files_is_refused(tmp_path, out, message):
    before = sorted(p.name for p in tmp_path.iterdir())
    result = run("eval", "--policy", "zero", "--episodes", 1, "--out", out, "--no-figures", cwd=tmp_path)
    assert result.returncode == 2 and message in one_line(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == before and not (REPO / "envs" / "new").exists()


def test_training_into_the_repository_is_refused():
    result = run("train", "--timesteps", 64, "--out", REPO, "--no-progress")
    assert result.returncode == 2 and "is the repository's root" in one_line(result)
    assert not (REPO / "checkpoints").exists() and not (REPO / "config.yml").exists()


def test_a_folder_of_another_commands_files_is_left_as_it_was(tmp_path):
    made = tmp_path / "made"
    made.mkdir()
    (made / "report.md").write_text("a result another command made\n")
    result = run("eval", "--policy", "zero", "--episodes", 1, "--out", made, "--no-figures")
    assert result.returncode == 2 and "holds files another command made (report.md)" in one_line(result)
    assert sorted(p.name for p in made.iterdir()) == ["report.md"]
    trained = run("train", "--timesteps", 64, "--out", made, "--no-progress")
    assert trained.returncode == 2 and "holds files another command made" in one_line(trained)


@pytest.mark.skipif(not Path("/sys").is_dir(), reason="needs a /sys to stand for a folder that cannot be written")
def test_an_out_that_cannot_be_written_is_one_line(tmp_path):
    result = run("eval", "--policy", "zero", "--episodes", 1, "--out", "/sys/prosgrasp_out", "--no-figures")
    assert result.returncode == 2 and one_line(result).startswith("error: cannot create --out /sys/prosgrasp_out:")


def test_the_lock_is_held_until_release_and_a_failed_write_leaves_no_temporary_file(tmp_path):
    folder = OutputFolder.claim(tmp_path / "a", "python -m eval")
    assert folder is not None and (tmp_path / "a" / LOCK_NAME).exists()
    assert OutputFolder.claim(tmp_path / "a", "python -m eval") is None  # a second claim, even from this process
    folder.release()
    again = OutputFolder.claim(tmp_path / "a", "python -m eval")
    assert again is not None
    again.release()
    target = tmp_path / "a" / "missing" / "x.json"  # its folder does not exist: the write fails
    with pytest.raises(OSError, match=f"cannot write {target}"):
        write_json_atomic(target, {"a": 1})
    assert not [p for p in (tmp_path / "a").rglob("*") if p.name.endswith(".tmp")]


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE stands for a full disk")
def test_training_onto_a_full_disk_stops_in_one_line_and_leaves_no_temporary_files(tmp_path):
    import resource
    import signal

    def small_disk():  # writes past 30 kB fail (EFBIG), as they would on a full disk (ENOSPC)
        resource.setrlimit(resource.RLIMIT_FSIZE, (30_000, 30_000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "train", "--no-progress", "--timesteps", "128", "--eval-freq", "0", "--checkpoint-freq", "64", "--out", str(out), "--hyperparams", "n_steps=64", "batch_size=32"]
    result = subprocess.run(cmd, preexec_fn=small_disk, capture_output=True, text=True, timeout=600)
    assert result.returncode == 1 and "cannot write checkpoint" in one_line(result)
    assert json.loads((out / "run.json").read_text())["status"] == "failed"
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")] and not (out / "checkpoints" / "LATEST").exists()
