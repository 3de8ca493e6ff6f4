"""What every prosgrasp command line shares: one-line errors and output folders."""

from __future__ import annotations

import sys
from pathlib import Path

USAGE_ERROR = 2  # exit status for bad input


def error(message: str) -> int:
    """Print ``error: message`` on one line and return the exit status for bad input."""
    print(f"error: {message}", file=sys.stderr)
    return USAGE_ERROR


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


def make_out_dir(path: Path) -> bool:
    """Create ``--out``; on failure say why in one line and return False."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        error(f"cannot create --out {path}: {exc.strerror}")
        return False
    return True


def git_commit() -> str | None:
    """The checkout's commit, for a run's record; None outside a git checkout."""
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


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
