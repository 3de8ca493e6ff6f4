"""One simulated grasp with a striker impulse: print a summary, write the trace and a plot.

    python -m envs.demo --material plastic --mass-kg 0.235 --grasp-force-n 2 --impulse-n 4 --out runs/demo

Writes ``trace.csv`` (the 1 kHz streams), ``trace.png`` (FSR and true force, d1^2 and the
cup's drop) and ``summary.json`` to ``--out``.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

from envs.cli import ArgumentParser
from envs.disturbances import DEFAULT_STRIKER_HIT, STRIKER_HIT_SIDES, STRIKER_MAX_FORCE_N
from envs.cups import MASS_RANGE_KG
from envs.trial import GRASP_FORCE_RANGE_N, MAX_DURATION_S
from features import SLIP_THRESHOLD_D1SQ, frequency_from_mass, haar_d1_energy


def build_parser() -> ArgumentParser:
    p = ArgumentParser(
        prog="python -m envs.demo",
        description="Simulate one grasp of a cup that a striker knocks; print a summary and plot the FSR trace."
    )
    p.add_argument("--material", default="plastic", help="cup material: metal, plastic or paper")
    p.add_argument("--mass-kg", type=float, default=0.235, help=f"cup mass (kg, {MASS_RANGE_KG[0]}-{MASS_RANGE_KG[1]})")
    p.add_argument("--grasp-force-n", type=float, default=2.0, help=f"grasp force asked of the hand (N, {GRASP_FORCE_RANGE_N[0]}-{GRASP_FORCE_RANGE_N[1]})")
    p.add_argument("--impulse-n", type=float, default=4.0, help=f"striker's peak force (N, 0-{STRIKER_MAX_FORCE_N:g}; 0: no knock)")
    p.add_argument("--impulse-time-s", type=float, default=0.2, help="when the striker hits (s, before --duration-s)")
    p.add_argument("--duration-s", type=float, default=0.6, help=f"recorded time (s, 0.016-{MAX_DURATION_S:g})")
    p.add_argument("--striker-hit", default=DEFAULT_STRIKER_HIT, choices=sorted(STRIKER_HIT_SIDES),
                   help="where the striker comes down on the cup's top")
    p.add_argument("--seed", type=int, default=0, help="seed of the wall's roughness and the sensor noise (>= 0)")
    p.add_argument("--no-noise", action="store_true", help="noise-free FSR")
    p.add_argument("--out", type=Path, default=Path("runs/demo"), help="output folder")
    return p


def summarize(record) -> dict:
    """Numbers a person checks first: the ringing, the slip, the Haar energy, the drop."""
    params = record.params
    cup = params["cup"]
    d1sq = haar_d1_energy(record.fsr_n)
    summary = {
        "material": params["material"],
        "mass_kg": params["mass_kg"],
        "grasp_force_n": params["grasp_force_n"],
        "impulse_n": params["impulse_n"],
        "striker_hit": params["striker_hit"],
        "holding_force_n": round(params["holding_force_n"], 4),
        "predicted_frequency_hz": round(frequency_from_mass(cup["mass_kg"], cup["stiffness_n_per_m"]), 2),
        "slip_onset_s": record.slip_onset_s,
        "max_d1sq": float(d1sq.max()),
        "d1sq_above_threshold": bool(d1sq.max() > SLIP_THRESHOLD_D1SQ),
        "final_drop_mm": round(float(record.object_drop_m[-1]) * 1e3, 4),
        "dropped": record.dropped,
        "crushed": record.crushed,
        "fsr_before_impulse_n": None,
        "ringing_peak_hz": None,
    }
    if record.impulse_time_s is not None:
        k = int(round(record.impulse_time_s * record.fs_hz))
        summary["fsr_before_impulse_n"] = round(float(record.fsr_n[max(0, k - 50) : k].mean()), 4)
        window = record.true_force_n[k + 10 : k + 10 + 256]
        if len(window) == 256:
            spectrum = np.abs(np.fft.rfft((window - window.mean()) * np.hanning(256), n=4096))
            summary["ringing_peak_hz"] = round(float(np.fft.rfftfreq(4096, 1 / record.fs_hz)[spectrum.argmax()]), 2)
    return summary


def plot(record, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ms = record.time_s * 1e3
    d1sq = haar_d1_energy(record.fsr_n)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True, constrained_layout=True)
    axes[0].plot(t_ms, record.fsr_n, lw=0.8, label="FSR reading")
    axes[0].plot(t_ms, record.true_force_n, lw=0.8, alpha=0.7, label="true force on FSR")
    axes[0].set_ylabel("force (N)")
    axes[1].semilogy(t_ms[1::2], np.maximum(d1sq, 1e-9), lw=0.8, color="C2", label="Haar $d_1^2$")
    axes[1].axhline(SLIP_THRESHOLD_D1SQ, color="k", ls="--", lw=0.8, label="threshold 0.01")
    axes[1].set_ylabel("$d_1^2$")
    axes[2].plot(t_ms, record.object_drop_m * 1e3, lw=0.8, color="C3", label="cup drop")
    axes[2].set_ylabel("drop (mm)")
    axes[2].set_xlabel("time (ms)")
    for ax in axes:
        if record.impulse_time_s is not None:
            ax.axvline(record.impulse_time_s * 1e3, color="grey", lw=0.6, ls=":")
        if record.slip_onset_s is not None:
            ax.axvline(record.slip_onset_s * 1e3, color="r", lw=0.6, ls="-.")
        ax.legend(loc="upper right", fontsize=8)
    p = record.params
    axes[0].set_title(f"{p['material']} cup, {p['mass_kg']} kg, grasp {p['grasp_force_n']} N, impulse {p['impulse_n']} N")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from envs.cli import USAGE_ERROR, error, make_out_dir, write_json_atomic
    from envs.trial import simulate_trial

    if args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    try:
        record = simulate_trial(
            args.material,
            args.mass_kg,
            args.grasp_force_n,
            args.impulse_n,
            duration_s=args.duration_s,
            seed=args.seed,
            noise=not args.no_noise,
            impulse_time_s=args.impulse_time_s,
            striker_hit=args.striker_hit,
        )
    except ValueError as exc:
        # simulate_trial names its keyword (mass_kg); the user typed the flag (--mass-kg).
        flags = {a.dest: a.option_strings[0] for a in parser._actions if a.option_strings}
        return error(re.sub(r"^\w+", lambda m: flags.get(m.group(0), m.group(0)), str(exc)))
    if not make_out_dir(args.out):
        return USAGE_ERROR
    summary = summarize(record)
    record.to_csv(args.out / "trace.csv")
    plot(record, args.out / "trace.png")
    write_json_atomic(args.out / "summary.json", {**summary, "params": record.params}, default=str)
    width = max(len(k) for k in summary)
    for key, value in summary.items():
        print(f"{key:<{width}}  {value}")
    print(f"wrote {args.out / 'trace.csv'}, {args.out / 'trace.png'}, {args.out / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
