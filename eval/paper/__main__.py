"""``python -m eval.paper``: both papers' experiments on the simulator, as a report (see ``eval.paper``)."""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import eval.paper
from envs.cli import USAGE_ERROR, ArgumentParser, error, make_out_dir, out_holds_another_run, progress_printer
from eval.paper.figures import plot_slips, plot_weight
from eval.paper.protocol import PAPER_PROTOCOL, PaperProtocol, run_slip_protocol
from eval.paper.protocol import run_weight_protocol
from eval.paper.report import PHYSICS, run_info, write_report

COMMAND = "python -m eval.paper"


def parser() -> ArgumentParser:
    p = ArgumentParser(prog=COMMAND, description=eval.paper.__doc__.split("\n\n")[0])
    p.add_argument(
        "--out", type=Path, default=None,
        help="report folder (default: runs/paper/seed<N>[-quick]); "
        "one that holds another run (other --seed or --quick) is refused",
    )  # fmt: skip
    p.add_argument("--quick", action="store_true", help="a small subset of every protocol (for tests)")
    p.add_argument("--seed", type=int, default=0, help="base seed; each trial gets its own seed from it")
    return p


def main(argv: list[str] | None = None, protocol: PaperProtocol | None = None) -> int:
    """The command line; ``protocol`` (default ``PaperProtocol()``) runs another protocol from Python,
    recorded in ``run.json`` where it differs from the default (``--quick`` takes its subset)."""
    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    if args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    if args.out is None:
        name = f"seed{args.seed}" + ("-quick" if args.quick else "")
        args.out = Path("runs/paper") / name
    identity = {"seed": args.seed, "quick": args.quick, "physics": PHYSICS}
    # A report of ProstheticGrasp-v0's physics (no "physics" key) is another run.
    if out_holds_another_run(args.out, COMMAND, identity, defaults={"physics": "v0"}) or not make_out_dir(args.out):
        return USAGE_ERROR
    protocol = dataclasses.replace(protocol or PAPER_PROTOCOL, quick=args.quick)
    started = time.monotonic()
    progress = progress_printer("trials")
    weight_trials, weight_table = run_weight_protocol(args.seed, progress, protocol=protocol)
    slip = run_slip_protocol(args.seed, progress, protocol=protocol)
    figures = plot_weight(weight_trials, args.out) + plot_slips(slip, args.out)
    info = run_info(args.seed, argv, protocol)
    summary = write_report(args.out, weight_trials, weight_table, slip, info, figures, time.monotonic() - started)
    for key, value in summary.items():
        if key != "table_iii_shape":
            print(f"{key}: {value}")
    print(f"wrote {args.out / 'report.md'} ({time.monotonic() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
