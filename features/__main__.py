"""Analyse a recorded force trace: slip events, impulses and mass estimates.

    python -m features analyze TRACE.csv --stiffness 107117 [--fs 1000] [--out trace.png]

The CSV needs a force column (``fsr_n``, ``force_n`` or ``force``, or ``--force-column``)
and, unless ``--fs`` is given, a time column in seconds (``time_s``, ``time`` or ``t``,
or ``--time-column``) with even sampling.  Exit status: 0 when the whole trace was
analysed, 1 when only its first part could be (the reason is printed), 2 on bad input.
"""

from __future__ import annotations

import csv
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from envs.cli import ArgumentParser, error
from features.slip import SLIP_THRESHOLD_D1SQ, SlipDetector, haar_d1_energy, predict_grip_decline
from features.streaming import StreamingMassEstimator
from features.weight import DEFAULT_SKIP_SAMPLES, MASS_METHODS, PAPER_WINDOW_SAMPLES

TIME_COLUMNS = ("time_s", "time", "t")
FORCE_COLUMNS = ("fsr_n", "force_n", "force")
MIN_SAMPLES = 64
UNEVEN_TOLERANCE = 0.01  # relative deviation of a time step from the median that counts as uneven


class TraceError(Exception):
    """A problem with the user's file, said in one line."""


@dataclass
class Trace:
    force_n: np.ndarray
    fs_hz: float
    problem: str | None = None  # why only a prefix was read


@dataclass
class TraceAnalysis:
    fs_hz: float
    n_samples: int
    slips: list[dict] = field(default_factory=list)
    masses: list[dict] = field(default_factory=list)
    d1sq: np.ndarray = field(default_factory=lambda: np.zeros(0))


def read_trace(path: Path, *, fs_hz: float | None, time_column: str | None, force_column: str | None) -> Trace:
    try:
        with path.open(newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise TraceError(f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise TraceError(f"{path} is not a text CSV file") from None
    if not rows:
        raise TraceError(f"{path} is empty")
    header = [h.strip() for h in rows[0]]
    force_name = _pick(header, force_column, FORCE_COLUMNS, "force", path)
    time_name = None if fs_hz is not None else _pick(header, time_column, TIME_COLUMNS, "time", path, hint=" (or pass --fs)")
    force_idx = header.index(force_name)
    time_idx = header.index(time_name) if time_name else None
    force, times, problem = [], [], None
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue  # blank line
        try:
            f = _number(row, force_idx, force_name)
            t = _number(row, time_idx, time_name) if time_idx is not None else None
        except ValueError as exc:
            problem = f"{path} line {line}: {exc}"
            break
        force.append(f)
        if t is not None:
            times.append(t)
    if time_idx is not None and len(times) >= 2:
        dt = np.diff(np.array(times))
        median = float(np.median(dt))
        if not median > 0:
            raise TraceError(f"{path}: the {time_name} column does not increase")
        bad = np.flatnonzero(np.abs(dt - median) > UNEVEN_TOLERANCE * median)
        if len(bad):
            k = int(bad[0])
            problem = problem or f"{path}: uneven sampling at line {k + 3} (step {dt[k] * 1e3:.3g} ms, median {median * 1e3:.3g} ms); resample, or pass --fs to ignore the time column"
            force = force[: k + 1]
        fs_hz = 1.0 / median
    if len(force) < MIN_SAMPLES:
        reason = f" ({problem})" if problem else ""
        raise TraceError(f"{path}: {len(force)} usable samples, at least {MIN_SAMPLES} needed{reason}")
    return Trace(np.array(force), float(fs_hz), problem)


def _pick(header, requested, defaults, what, path, hint=""):
    if requested is not None:
        if requested not in header:
            raise TraceError(f"{path} has no column {requested!r} (columns: {', '.join(header)})")
        return requested
    for name in defaults:
        if name in header:
            return name
    raise TraceError(f"{path} has no {what} column (looked for {', '.join(defaults)}; columns: {', '.join(header)}){hint}")


def _number(row: list[str], idx: int, name: str) -> float:
    cell = row[idx].strip() if idx < len(row) else ""
    try:
        value = float(cell)
    except ValueError:
        raise ValueError(f"column {name}: {cell!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"column {name}: {cell!r} is not a finite number")
    return value


def analyze_trace(force_n: np.ndarray, fs_hz: float, stiffness_n_per_m: float, *, method: str = "interpolated", threshold: float = SLIP_THRESHOLD_D1SQ) -> TraceAnalysis:
    """Run the streaming slip detector and mass estimator over a trace, as the hand would."""
    skip = int(round(DEFAULT_SKIP_SAMPLES * fs_hz / 1000.0))
    window = int(round(PAPER_WINDOW_SAMPLES * fs_hz / 1000.0))
    slip = SlipDetector(threshold=threshold, fs_hz=fs_hz)
    mass = StreamingMassEstimator(fs_hz, stiffness_n_per_m, method=method, skip_samples=skip, window_samples=window)
    result = TraceAnalysis(fs_hz=fs_hz, n_samples=len(force_n), d1sq=haar_d1_energy(force_n))
    open_event: dict | None = None
    for value in force_n:
        if slip.update(value):
            open_event = {"time_s": slip.time_s, "d1sq_max": slip.d1sq}
            result.slips.append(open_event)
        if open_event is not None:
            open_event["d1sq_max"] = slip.event_d1sq_max
        before = mass.n_estimates
        estimate = mass.update(value)
        if mass.n_estimates > before:
            result.masses.append(
                {
                    "impulse_time_s": mass.latest_onset_index / fs_hz,
                    "mass_kg": estimate.mass_kg,
                    "frequency_hz": estimate.frequency_hz,
                    "quality": estimate.quality,
                }
            )
    for event in result.slips:
        event["predicted_decline_n"] = float(predict_grip_decline(event["d1sq_max"]))
    return result


def plot_analysis(force_n, analysis: TraceAnalysis, threshold: float, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(len(force_n)) / analysis.fs_hz
    fig, (ax_f, ax_d) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, constrained_layout=True)
    ax_f.plot(t, force_n, lw=0.8, label="force")
    ax_d.semilogy(t[1 : 2 * len(analysis.d1sq) : 2], np.maximum(analysis.d1sq, 1e-9), lw=0.8, color="C2", label="$d_1^2$")
    ax_d.axhline(threshold, color="k", ls="--", lw=0.8, label=f"threshold {threshold:g}")
    for event in analysis.slips:
        for ax in (ax_f, ax_d):
            ax.axvline(event["time_s"], color="r", lw=0.8, ls="-.")
    for est in analysis.masses:
        ax_f.axvline(est["impulse_time_s"], color="grey", lw=0.8, ls=":")
        ax_f.annotate(f"{est['mass_kg']:.3f} kg", (est["impulse_time_s"], ax_f.get_ylim()[1]), fontsize=8, va="top")
    ax_f.set_ylabel("force (N)")
    ax_d.set_ylabel("$d_1^2$ (N$^2$)")
    ax_d.set_xlabel("time (s)")
    ax_f.set_title(title)
    ax_f.legend(loc="upper right", fontsize=8)
    ax_d.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def build_parser() -> ArgumentParser:
    # envs.cli imports no MuJoCo (envs/__init__.py loads the simulator on first use), so the
    # analysis of a recording shares the other commands' one-line errors without a simulator.
    parser = ArgumentParser(prog="python -m features", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="slip events and mass estimates of a recorded trace")
    a.add_argument("trace", type=Path, help="CSV file with time and force columns")
    a.add_argument("--stiffness", type=float, required=True, help="the object's equivalent stiffness k_e (N/m)")
    a.add_argument("--fs", type=float, default=None, help="sample rate (Hz); ignores the time column")
    a.add_argument("--time-column", default=None, help=f"time column in s (default: first of {', '.join(TIME_COLUMNS)})")
    a.add_argument("--force-column", default=None, help=f"force column in N (default: first of {', '.join(FORCE_COLUMNS)})")
    a.add_argument("--method", default="interpolated", choices=MASS_METHODS, help="mass estimation method")
    a.add_argument("--threshold", type=float, default=SLIP_THRESHOLD_D1SQ, help="slip threshold on d1^2 (N^2)")
    a.add_argument("--out", type=Path, default=None, help="plot file (default: TRACE.analysis.png beside the trace)")
    return parser


def check_plot_path(path: Path) -> None:
    """``--out`` must be a file whose suffix matplotlib can write, checked before the analysis."""
    from matplotlib.backend_bases import FigureCanvasBase

    kinds = sorted(FigureCanvasBase.get_supported_filetypes())
    if path.is_dir():
        raise TraceError(f"--out {path} is a folder; give the plot's file name, e.g. {path / 'analysis.png'}")
    if path.suffix.lstrip(".").lower() not in kinds:
        raise TraceError(f"--out {path} must end in one of .{', .'.join(kinds)}")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if not (math.isfinite(args.stiffness) and args.stiffness > 0):
            raise TraceError(f"--stiffness must be > 0 N/m, got {args.stiffness}")
        if args.fs is not None and not (math.isfinite(args.fs) and args.fs > 0):
            raise TraceError(f"--fs must be > 0 Hz, got {args.fs}")
        if not (math.isfinite(args.threshold) and args.threshold > 0):
            raise TraceError(f"--threshold must be > 0, got {args.threshold}")
        if args.out is not None:
            check_plot_path(args.out)
        trace = read_trace(args.trace, fs_hz=args.fs, time_column=args.time_column, force_column=args.force_column)
        if len(trace.force_n) < int(round((DEFAULT_SKIP_SAMPLES + PAPER_WINDOW_SAMPLES) * trace.fs_hz / 1000.0)):
            print(f"note: {len(trace.force_n)} samples are fewer than one mass-estimation window; slip events only")
        analysis = analyze_trace(trace.force_n, trace.fs_hz, args.stiffness, method=args.method, threshold=args.threshold)
    except TraceError as exc:
        return error(str(exc))
    if trace.problem:
        print(f"warning: {trace.problem}; analysed the first {len(trace.force_n)} samples", file=sys.stderr)
    print(f"{args.trace}: {analysis.n_samples} samples at {analysis.fs_hz:g} Hz ({analysis.n_samples / analysis.fs_hz:.3f} s)")
    print(f"slip events (d1^2 > {args.threshold:g}; times from the first sample): {len(analysis.slips)}")
    for e in analysis.slips:
        print(f"  t = {e['time_s']:.3f} s  d1^2 max {e['d1sq_max']:.4f}  predicted grip decline {e['predicted_decline_n']:.3f} N")
    print(f"impulses with a mass estimate ({args.method}, k_e = {args.stiffness:g} N/m): {len(analysis.masses)}")
    for m in analysis.masses:
        print(f"  t = {m['impulse_time_s']:.3f} s  mass {m['mass_kg']:.4f} kg  at {m['frequency_hz']:.2f} Hz  quality {m['quality']:.2f}")
    out = args.out or args.trace.with_name(args.trace.name + ".analysis.png")
    try:
        plot_analysis(trace.force_n, analysis, args.threshold, out, args.trace.name)
    except OSError as exc:
        return error(f"cannot write the plot {out}: {exc.strerror}")
    print(f"wrote {out}")
    return 1 if trace.problem else 0


if __name__ == "__main__":
    sys.exit(main())
