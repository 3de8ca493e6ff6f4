"""``eval.experiments.calibrate`` on many configurations, two at a time, each line appended to a .jsonl file.

    python -m eval.experiments.runner CONFIGS OUT.jsonl [--dry-run] [--quick] [--workers 2]

Each configuration runs in a process of its own (``python -m eval.experiments.calibrate CFG OUT``),
which appends its line, so the lines come out in the order the runs finish.
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

RUN_TIMEOUT_S = 600  # one configuration's longest run


def run_configs(configs: list[dict], out: Path, workers: int = 2) -> int:
    """``calibrate`` on each configuration, ``workers`` at a time, appending to ``out``; returns how
    many failed (each told on stderr in one line, and left out of ``out``)."""

    def run(cfg: dict) -> subprocess.CompletedProcess:
        command = [sys.executable, "-m", "eval.experiments.calibrate", json.dumps(cfg), str(out)]
        return subprocess.run(command, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)

    failed = 0
    with ThreadPoolExecutor(workers) as pool:
        for cfg, result in zip(configs, pool.map(run, configs)):
            if result.returncode != 0:
                failed += 1
                last = (result.stderr.strip().splitlines() or ["no message"])[-1]
                print(f"failed: {json.dumps(cfg)}: {last}", file=sys.stderr)
    return failed


def add_run_options(parser) -> None:
    """The options every command that runs many configurations shares."""
    parser.add_argument("--quick", action="store_true", help="run eval.paper --quick's subset of the protocols")
    parser.add_argument("--dry-run", action="store_true", help="print the configurations, one JSON line each; run none")
    parser.add_argument("--workers", type=int, default=2, help="configurations run at a time")


def run_or_list(configs: list[dict], out: Path | None, args) -> int:
    """Print the configurations (``--dry-run``) or run them into ``out``; the exit status."""
    if args.quick:
        configs = [{**cfg, "quick": True} for cfg in configs]
    from envs.cli import error
    from eval.experiments.calibrate import overrides

    for cfg in configs:  # a bad configuration stops the command, in one line, before any set runs
        try:
            overrides(cfg)
        except (ValueError, TypeError, KeyError) as exc:
            return error(f"bad configuration {json.dumps(cfg)}: {exc}")
    if args.dry_run:
        for cfg in configs:
            print(json.dumps(cfg))
        return 0
    if args.workers < 1:
        return error(f"--workers must be >= 1, got {args.workers}")
    failed = run_configs(configs, out.resolve(), args.workers)
    print(f"{len(configs) - failed} of {len(configs)} sets appended to {out}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    """``python -m eval.experiments.runner CONFIGS OUT``: the configurations of a file, one JSON
    object a line (``-`` reads standard input), each run by ``calibrate`` into ``OUT``."""
    from envs.cli import ArgumentParser, error

    parser = ArgumentParser(prog="python -m eval.experiments.runner", description=main.__doc__.split("\n")[0])
    parser.add_argument("configs", help="a file of configurations, one JSON object a line; - for standard input")
    parser.add_argument("out", type=Path, help="the .jsonl file to append each run's line to")
    add_run_options(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        text = sys.stdin.read() if args.configs == "-" else Path(args.configs).read_text()
        configs = [json.loads(line) for line in text.splitlines() if line.strip()]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return error(f"cannot read configurations from {args.configs}: {exc}")
    return run_or_list(configs, args.out, args)


if __name__ == "__main__":
    sys.exit(main())
