"""What every prosgrasp command line shares: one-line errors and output folders."""

from __future__ import annotations

import sys
from pathlib import Path

USAGE_ERROR = 2  # exit status for bad input


def error(message: str) -> int:
    """Print ``error: message`` on one line and return the exit status for bad input."""
    print(f"error: {message}", file=sys.stderr)
    return USAGE_ERROR


def make_out_dir(path: Path) -> bool:
    """Create ``--out``; on failure say why in one line and return False."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        error(f"cannot create --out {path}: {exc.strerror}")
        return False
    return True
