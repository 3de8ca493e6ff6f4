"""What every prosgrasp command line shares: one-line errors, output folders and the files
written into them (atomically: a killed run never leaves half a file).

Standard library only, and ``import envs`` loads the simulator on first use, so commands that
run without MuJoCo (``python -m features`` on recordings) share these helpers too."""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import os
import re
import sys
from pathlib import Path

USAGE_ERROR = 2  # exit status for bad input


def error(message: str) -> int:
    """Print ``error: message`` on one line and return the exit status for bad input."""
    print(f"error: {message}", file=sys.stderr)
    return USAGE_ERROR


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with each option's default, except where it is None or the option is
    required: "(default: None)" tells nothing, and such options say in words what happens."""

    def _get_help_string(self, action):
        if action.default is None or action.required:
            return action.help
        return super()._get_help_string(action)


class ArgumentParser(argparse.ArgumentParser):
    """The commands' parser: ``--help`` with defaults (``HelpFormatter``), and a mistyped
    option is one ``error:`` line naming it, with exit status 2, not a usage dump."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(USAGE_ERROR, f"error: {message} (see {self.prog} --help)\n")


def safe_name(text: str, default: str = "_") -> str:
    """``text`` as one safe file or folder name: runs of anything but letters, digits, ``_``,
    ``.`` and ``-`` become ``_`` (so no ``/``), and leading dots and underscores go (no ``..``,
    no hidden file); ``default`` where nothing is left.  Names the sweep's folder and trials,
    and the evaluator's per-policy files."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).lstrip("._").rstrip("_") or default


def parse_key_values(items: list[str], option: str) -> dict:
    """``KEY=VALUE`` words as a dict of YAML values (read with ``safe_load``); a ValueError
    in one line naming ``option`` for a word that is not one."""
    import yaml

    values = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"{option} takes KEY=VALUE, got {item!r}")
        try:
            values[key] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ValueError(f"{option} {key}: {value!r} is not a YAML value") from None
    return values


def env_kwargs_from_words(items: list[str], owners: dict[str, str]) -> dict:
    """``--env-kwargs KEY=VALUE ...`` as a dict of YAML values; a ValueError in one line for a
    key that another option sets (``owners`` maps each such key to the option that does)."""
    kwargs = parse_key_values(items, "--env-kwargs")
    for key, owner in owners.items():
        if key in kwargs:
            raise ValueError(f"--env-kwargs sets the environment's options; {key} is {owner}")
    return kwargs


@contextlib.contextmanager
def sigterm_as_interrupt():
    """Within the block a SIGTERM (``kill``, a batch scheduler's stop) raises ``KeyboardInterrupt``,
    so it ends a command as Ctrl-C does: a training run records its last checkpoint, a sweep ends
    its workers, and the command says how to resume.  Outside the main thread, which alone may set
    handlers, it does nothing."""
    import signal
    import threading

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, interrupt) if in_main else None
    try:
        yield
    finally:
        if previous is not None:  # None: the handler was set outside Python and cannot be put back
            signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def stops_deferred():
    """Within the block Ctrl-C and SIGTERM wait: a stop that arrives is delivered again, to the
    handler that was there before, when the block ends, so the clean-up that a first stop started
    (ending workers, recording a run) is not cut short by a second one.  A third stop, the second
    within the block, is delivered at once: a clean-up that hangs can still be stopped.

    Python runs signal handlers in the main thread whichever thread the signal reached, so the
    handlers are swapped (a signal mask would hold the signal off the main thread only).  The
    stop is re-raised rather than turned into ``KeyboardInterrupt``: a spawned worker, whose
    SIGTERM is the default, dies of it as its pool asked.  A signal that is ignored, or whose
    handler was set outside Python, is left alone.  Outside the main thread it does nothing."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    arrived: list[int] = []
    previous: dict[int, object] = {}

    def restore() -> None:
        while previous:
            signum, handler = previous.popitem()
            signal.signal(signum, handler)

    def hold(signum, frame):
        arrived.append(signum)
        if len(arrived) > 1:
            restore()
            signal.raise_signal(signum)

    try:
        for signum in (signal.SIGINT, signal.SIGTERM):
            handler = signal.getsignal(signum)
            if handler is not None and handler is not signal.SIG_IGN:
                previous[signum] = signal.signal(signum, hold)
        yield
    finally:
        restore()
    if arrived:
        signal.raise_signal(arrived[0])


def run_command(main) -> None:
    """``sys.exit(main())`` for a ``python -m`` entry point, under ``sigterm_as_interrupt``; a stop
    that the command does not handle itself (during its imports or checks) exits 130 in one line."""
    try:
        with sigterm_as_interrupt():
            status = main()
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        status = 130
    sys.exit(status)


@contextlib.contextmanager
def worker_pool(workers: int):
    """A ``ProcessPoolExecutor`` of ``workers`` spawned processes (each its own MuJoCo, numba
    and torch) that ends with its command.

    Within it a SIGTERM is raised as ``KeyboardInterrupt`` (``sigterm_as_interrupt``), and leaving
    the block by any exception terminates the workers still running: killed sweeps used to leave
    their trials training, two of them in one trial's folder once the sweep was restarted."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with sigterm_as_interrupt():
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
        try:
            yield pool
        except BaseException:
            # A second Ctrl-C or SIGTERM must not cut the clean-up short and leave workers training.
            with stops_deferred():
                for process in list((pool._processes or {}).values()):  # the executor has no public kill
                    process.terminate()
                pool.shutdown(wait=True, cancel_futures=True)
            raise
        else:
            pool.shutdown(wait=True)


def progress_printer(unit: str = "", stream=None):
    """``progress(done, total, label)``: a one-line bar on stderr, redrawn at most twice a second."""
    import time

    out = stream or sys.stderr
    state = {"last": 0.0}

    def progress(done: int, total: int, label: str) -> None:
        now = time.monotonic()
        if done == total or now - state["last"] > 0.5:
            state["last"] = now
            filled = int(30 * done / total)
            out.write(f"\r{label[-30:]:<30} [{'#' * filled}{'.' * (30 - filled)}] {done}/{total} {unit}".rstrip())
            if done == total:
                out.write("\n")
            out.flush()

    return progress


MAX_NAME_BYTES = 255  # one path component, on the file systems these commands write to
SOURCE_FOLDERS = ("envs", "features", "agents", "train", "eval", "tests", "docs", ".git", ".ci")
LOCK_NAME = ".prosgrasp.lock"


class OutputError(OSError):
    """A file or folder that cannot be written, said in one line naming it."""


def checked_out_path(path: Path) -> str | None:
    """Why ``--out path`` cannot be used, in words, or None: the working folder itself, a
    name too long for the file system, the repository's root or its source folders."""
    text = str(path)
    if text in ("", "."):
        return "--out must name a folder of its own, not the working folder"
    if any(len(part.encode()) > MAX_NAME_BYTES for part in Path(text).parts):
        return f"--out {text[:60]}... has a name longer than {MAX_NAME_BYTES} bytes"
    resolved = Path(text).resolve()
    repo = Path(__file__).resolve().parents[1]
    if (repo / ".git").exists():
        if resolved == repo:
            return f"--out {path} is the repository's root; pass a folder under runs/ or results/"
        for name in SOURCE_FOLDERS:
            if resolved == repo / name or (repo / name) in resolved.parents:
                return f"--out {path} is inside the source folder {name}/; pass a folder under runs/ or results/"
    return None


class OutputFolder:
    """An ``--out`` claimed by one command until ``release()`` (or the end of a ``with``):
    checked (``checked_out_path``), created, and locked, so that a second command on the same
    folder is refused in one line while the first runs; then the folder must be empty or
    hold a ``run.json`` of the same command and ``identity`` (see ``out_holds_another_run``), or
    the command's own ``record`` (a sweep's ``sweep.yml``).

    Use ``OutputFolder.claim(...)``: None after a one-line error."""

    def __init__(self, path: Path, lock) -> None:
        self.path, self._lock = path, lock

    @classmethod
    def claim(cls, path: Path, command: str, identity: dict | None = None, defaults: dict | None = None, record: str = "run.json") -> "OutputFolder | None":
        from filelock import FileLock, Timeout

        problem = checked_out_path(path)
        if problem:
            error(problem)
            return None
        # Checked before anything is written (a refused folder is left as it was), and again
        # under the lock, where no other command can be changing it.
        if path.is_dir() and (out_holds_another_run(path, command, identity or {}, defaults) or _holds_foreign_files(path, record)):
            return None
        if not make_out_dir(path):
            return None
        lock = FileLock(str(path / LOCK_NAME), timeout=0)
        try:
            lock.acquire()
        except Timeout:
            error(f"--out {path} is in use by another running command; wait for it to end or pass another --out")
            return None
        except OSError as exc:
            error(f"cannot write to --out {path}: {exc.strerror or exc}")
            return None
        folder = cls(path, lock)
        if out_holds_another_run(path, command, identity or {}, defaults) or _holds_foreign_files(path, record):
            folder.release()
            return None
        return folder

    def release(self) -> None:
        self._lock.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _holds_foreign_files(path: Path, record: str) -> bool:
    """True, after a one-line error, where ``path`` holds files but not the command's ``record``."""
    if (path / record).is_file():
        return False
    others = sorted(p.name for p in path.iterdir() if p.name != LOCK_NAME)
    if others:
        error(f"--out {path} holds files another command made ({', '.join(others[:3])}{', ...' if len(others) > 3 else ''}) and no {record}; pass another --out")
        return True
    return False


def make_out_dir(path: Path) -> bool:
    """Create ``--out``; on failure say why in one line and return False."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        error(f"cannot create --out {path}: {exc.strerror}")
        return False
    return True


def out_holds_another_run(path: Path, command: str, identity: dict, defaults: dict | None = None) -> bool:
    """True, after a one-line error, where ``--out`` already holds a ``run.json`` that another
    command made (its ``command`` does not start with ``command``, e.g. ``python -m eval``), or
    whose ``identity`` keys differ from this run's: writing there would mix two runs' files or
    replace a result another command made.  ``defaults`` give a key's value in records written
    before it was recorded.  The same command again is allowed (it reruns or resumes)."""
    record = path / "run.json"
    if not record.is_file():
        return False
    try:
        recorded = json.loads(record.read_text())
    except (OSError, ValueError):
        recorded = None
    if not isinstance(recorded, dict):
        error(f"--out {path} holds an unreadable run.json; pass another --out")
        return True
    made_by = str(recorded.get("command", ""))
    if made_by.split()[:3] != command.split()[:3]:
        error(f"--out {path} holds a run of another command ({made_by or 'unknown'}); pass another --out")
        return True
    missing = object()
    differ = [key for key, value in identity.items() if json_safe(recorded.get(key, (defaults or {}).get(key, missing))) != json_safe(value)]
    if differ:
        error(f"--out {path} holds another run ({made_by}; other {', '.join(differ)}); pass another --out")
        return True
    return False


def git_commit() -> str | None:
    """The checkout's commit, for a run's record; None outside a git checkout."""
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


# What a run's code is read from: the packages' Python, MJCF and YAML (tests/ is not imported).
CODE_PACKAGES = ("agents", "envs", "eval", "features", "train")
CODE_SUFFIXES = (".py", ".xml", ".yml")
PROJECT_ROOT = Path(__file__).resolve().parent.parent


def source_files(root: Path = PROJECT_ROOT, skip: Path | None = None) -> dict[str, str]:
    """SHA-256 of each code file under ``root``'s packages, by path relative to ``root``;
    files under ``skip`` (an output folder inside a package) are left out."""
    import hashlib

    skip = skip.resolve() if skip is not None else None
    digests = {}
    for package in CODE_PACKAGES:
        for path in sorted((root / package).rglob("*")):
            if path.suffix not in CODE_SUFFIXES or "__pycache__" in path.parts or not path.is_file():
                continue
            if skip is not None and path.resolve().is_relative_to(skip):
                continue
            digests[path.relative_to(root).as_posix()] = hashlib.sha256(path.read_bytes()).hexdigest()
    return digests


def changed_source(before: dict[str, str], root: Path = PROJECT_ROOT, skip: Path | None = None) -> str | None:
    """The first code file (by path) added, removed or edited since ``before`` was taken with
    :func:`source_files`, as ``"train/run.py (edited)"``; None where nothing changed."""
    now = source_files(root, skip)
    for name in sorted(before.keys() | now.keys()):
        if before.get(name) != now.get(name):
            return f"{name} ({'added' if name not in before else 'removed' if name not in now else 'edited'})"
    return None


def package_versions(names) -> dict:
    """Installed versions of ``names`` (None where missing), for a run's record."""
    from importlib import metadata

    versions = {}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def json_safe(value):
    """``value`` with non-finite floats as None and numpy scalars as Python numbers, at any
    depth, so it is valid JSON (a metric that does not apply is NaN)."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def temporary_name(path: Path) -> Path:
    """A temporary file beside ``path`` that no other process shares (its pid and a random
    part), hidden, so a killed writer's leftover never looks like a result."""
    return path.with_name(f".{path.name}.{os.getpid()}.{os.urandom(4).hex()}.tmp")


def write_atomic(path: Path, write, binary: bool = False) -> None:
    """``write(file)`` into a temporary file (text, or ``binary``), then rename it to ``path``;
    on failure no temporary file is left and an ``OutputError`` names ``path``."""
    tmp = temporary_name(path)
    try:
        with (tmp.open("wb") if binary else tmp.open("w", newline="")) as fh:
            write(fh)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)


def write_json_atomic(path: Path, data, default=None) -> None:
    """Write ``data`` as indented JSON through a temporary file and a rename (``default`` as
    in ``json.dumps``, for values JSON has no type for)."""
    text = json.dumps(data, indent=2, default=default)
    write_atomic(path, lambda fh: fh.write(text))


def write_csv_atomic(path: Path, rows: list[dict], columns=None) -> None:
    """Write ``rows`` as CSV (``columns``, default the first row's keys; extra keys are
    left out) through a temporary file and a rename."""
    columns = list(columns or (rows[0].keys() if rows else []))

    def write(fh):
        if columns:  # no rows and no columns: an empty file
            writer = csv.DictWriter(fh, columns, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(rows)

    write_atomic(path, write)
