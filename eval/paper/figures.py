"""The report's figures (matplotlib, written as PNG into the report's folder)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eval.paper.tables import read_csv
from features import MASS_METHODS, SLIP_THRESHOLD_D1SQ, haar_d1_energy, predict_grip_decline


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_weight(trials: list[dict], out: Path) -> list[str]:
    """Each material's estimates, trial by trial, against the true masses (cf. the weight paper's Figs. 5-7)."""
    plt = _pyplot()
    names = []
    for material in ("metal", "plastic", "paper"):
        rows = [t for t in trials if t["material"] == material]
        fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
        for group in sorted({t["group"] for t in rows}):
            g = [t for t in rows if t["group"] == group]
            x = np.arange(1, len(g) + 1)
            line = ax.axhline(g[0]["true_mass_kg"], lw=0.8, ls="--", color="grey")
            for marker, method in zip("os^", MASS_METHODS):
                ax.plot(x, [t[f"{method}_mass_kg"] for t in g], marker=marker, ls="", ms=4, label=f"{group}: {method}")
        line.set_label("true mass")
        ax.set_xlabel("experiment number (grasp force x disturbing force)")
        ax.set_ylabel("estimated mass (kg)")
        ax.set_title(f"Estimated weight of the {material} cup (cf. weight paper Figs. 5-7)")
        ax.legend(fontsize=6, ncol=3)
        name = f"weight_{material}.png"
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        names.append(name)
    return names


def plot_slips(slip: dict, out: Path) -> list[str]:
    """Each material's hardest slip (cf. the slip paper's Figs. 8-10), Fig. 11 and the d1^2 classes."""
    plt = _pyplot()
    names = []
    for material, figure in (("metal", 8), ("plastic", 9), ("paper", 10)):
        rows = [t for t in slip["trials"] if t["material"] == material and t["slipped"]]
        if rows:
            hardest = max(rows, key=lambda r: r["disturbing_force_n"])
            names.append(_plot_slip(hardest, figure, slip["protocol"], out, plt))
    names.append(plot_decline(slip, out, plt))
    names.append(plot_d1sq_classes(slip, out, plt))
    return names


def _plot_slip(t: dict, figure: int, protocol, out: Path, plt) -> str:
    """One slip's FSR reading and its d1^2 against the threshold."""
    record = t["record"]
    ms = record.time_s * 1e3
    fig, (ax_f, ax_d) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True, constrained_layout=True)
    ax_f.plot(ms, record.fsr_n, lw=0.8)
    ax_f.axvline(t["slip_onset_s"] * 1e3, color="r", ls="-.", lw=0.8, label="true slip onset")
    ax_f.set_ylabel("FSR force (N)")
    d1 = haar_d1_energy(record.fsr_n)
    ax_d.semilogy(ms[1 : 2 * len(d1) : 2], np.maximum(d1, 1e-9), lw=0.8, color="C2")
    ax_d.axhline(SLIP_THRESHOLD_D1SQ, color="k", ls="--", lw=0.8, label="threshold 0.01")
    ax_d.set_ylabel("$d_1^2$")
    ax_d.set_xlabel("time (ms)")
    ax_f.set_xlim(protocol.impulse_time_s * 1e3 - 50, protocol.impulse_time_s * 1e3 + 250)
    title = f"{t['material']} cup {t['mass_kg']} kg, {t['disturbing_force_n']:g} N knock (cf. slip paper Fig. {figure})"
    ax_f.set_title(title)
    ax_f.legend(fontsize=7)
    ax_d.legend(fontsize=7)
    name = f"slip_{t['material']}.png"
    fig.savefig(out / name, dpi=120)
    plt.close(fig)
    return name


def plot_decline(slip: dict, out: Path, plt) -> str:
    """The declines against d1^2 max, simulated and printed, with eq. 7 and the refit (cf. Fig. 11)."""
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    paper = read_csv("slip_experiments.csv")
    px = np.array([float(r["d1sq_max"]) for r in paper])
    ax.plot(px, [float(r["grip_force_decline_N"]) for r in paper], "k^", ms=4, label="paper, Table III")
    sim = [t for t in slip["trials"] if t["slipped"] and t["delta_f_n"] is not None]
    ax.plot([t["d1sq_max"] for t in sim], [t["delta_f_n"] for t in sim], "o", ms=4, label="simulation")
    xs = np.geomspace(min([*px, *(t["d1sq_max"] for t in sim)]), max([*px, *(t["d1sq_max"] for t in sim)]), 100)
    ax.plot(xs, predict_grip_decline(xs), "k-", lw=0.8, label="eq. 7 (paper)")
    fit = slip["fit"]
    if fit is not None:
        ax.plot(xs, fit.predict(xs), "C0-", lw=0.8, label=f"fit: {fit.a1:.4f} ln(d1^2) + {fit.a2:.4f}")
    ax.set_xscale("log")
    ax.set_xlabel("$d_1^2$ max")
    ax.set_ylabel("grip-force decline (N)")
    ax.set_title("Decline against vibration energy (cf. slip paper Fig. 11)")
    ax.legend(fontsize=7)
    fig.savefig(out / "fig11_decline.png", dpi=120)
    plt.close(fig)
    return "fig11_decline.png"


def plot_d1sq_classes(slip: dict, out: Path, plt) -> str:
    """Every Table III trial that slips and every no-slip trial that holds (with their repeats),
    one row of points per knock or kind, against the threshold."""
    table = slip["trials"] + slip["repeats"]
    groups = [
        (f"slips, knock {d:g} N", [t for t in table if t["slipped"] and t["disturbing_force_n"] == d])
        for d in slip["protocol"].slip_disturbances_n
    ]
    holds = [t for t in slip["no_slip"] + slip["no_slip_repeats"] if not t["slipped"]]
    kinds = dict.fromkeys(t["kind"] for t in holds)
    groups += [(f"holds, {kind}", [t for t in holds if t["kind"] == kind]) for kind in kinds]
    groups = [(label, rows) for label, rows in groups if rows]
    fig, ax = plt.subplots(figsize=(7, 0.45 * len(groups) + 1.4), constrained_layout=True)
    jitter = np.random.default_rng(0)  # spreads the points of a row vertically, for the eye only
    colours = {"metal": "C7", "plastic": "C0", "paper": "C1"}
    for y, (label, rows) in enumerate(groups):
        for material, colour in colours.items():
            x = [max(t["d1sq_max"], 1e-6) for t in rows if t["material"] == material]
            label_once = material if y == 0 else None
            ax.plot(x, y + jitter.uniform(-0.25, 0.25, len(x)), "o", ms=2.5, alpha=0.6, color=colour, label=label_once)
    ax.axvline(SLIP_THRESHOLD_D1SQ, color="k", ls="--", lw=0.8, label="threshold 0.01")
    ax.set_xscale("log")
    ax.set_yticks(range(len(groups)), [label for label, _ in groups])
    ax.invert_yaxis()
    ax.set_xlabel("$d_1^2$ max")
    ax.set_title("Trials that slip against trials that hold, with their repeats", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    fig.savefig(out / "d1sq_classes.png", dpi=120)
    plt.close(fig)
    return "d1sq_classes.png"
