"""``python -m eval.paper``: both papers' experiments on the simulator, as a report (see ``eval.paper``)."""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import eval.paper
from envs.cli import USAGE_ERROR, ArgumentParser, error, make_out_dir, out_holds_another_run, progress_printer
from eval.paper.figures import plot_slips, plot_weight
from eval.paper.protocol import PAPER_PROTOCOL, PaperProtocol, parse_placement, placement_label, run_slip_protocol
from eval.paper.protocol import run_weight_protocol
from eval.paper.report import run_info, write_report

COMMAND = "python -m eval.paper"


def parser() -> ArgumentParser:
    p = ArgumentParser(prog=COMMAND, description=eval.paper.__doc__.split("\n\n")[0])
    p.add_argument(
        "--out", type=Path, default=None,
        help="report folder (default: runs/paper/seed<N>[-quick][-placement<P>]); "
        "one that holds another run (other --seed, --quick or --placement) is refused",
    )  # fmt: skip
    p.add_argument("--quick", action="store_true", help="a small subset of every protocol (for tests)")
    p.add_argument("--seed", type=int, default=0, help="base seed; each trial gets its own seed from it")
    p.add_argument(
        "--placement", default="0",
        help="where every trial places the pads on the cup wall's texture: a fraction of its wavelength in [0, 1), "
        "or 'drawn' from each trial's seed",
    )  # fmt: skip
    return p


def main(argv: list[str] | None = None, protocol: PaperProtocol | None = None) -> int:
    """The command line; ``protocol`` (default ``PaperProtocol()``) runs another protocol from Python,
    recorded in ``run.json`` where it differs from the default (``--quick`` takes its subset)."""
    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    if args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    try:
        placement = parse_placement(args.placement)
    except ValueError as exc:
        return error(str(exc))
    label = placement_label(placement)
    if args.out is None:
        name = f"seed{args.seed}" + ("-quick" if args.quick else "") + ("" if label == "0" else f"-placement{label}")
        args.out = Path("runs/paper") / name
    identity = {"seed": args.seed, "quick": args.quick, "placement": label}
    # Reports from before --placement existed were all placed at 0.
    if out_holds_another_run(args.out, COMMAND, identity, defaults={"placement": "0"}) or not make_out_dir(args.out):
        return USAGE_ERROR
    protocol = dataclasses.replace(protocol or PAPER_PROTOCOL, quick=args.quick)
    started = time.monotonic()
    progress = progress_printer("trials")
    weight_trials, weight_table = run_weight_protocol(args.seed, progress, placement, protocol=protocol)
    slip = run_slip_protocol(args.seed, progress, placement, protocol=protocol)
    figures = plot_weight(weight_trials, args.out) + plot_slips(slip, args.out)
    info = run_info(args.seed, argv, placement, protocol)
    summary = write_report(args.out, weight_trials, weight_table, slip, info, figures, time.monotonic() - started)
    for key, value in summary.items():
        if key != "table_iii_shape":
            print(f"{key}: {value}")
    print(f"wrote {args.out / 'report.md'} ({time.monotonic() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
