"""Re-run both papers' experiments on the simulator and write them beside the printed tables.

    python -m eval.paper [--out results/paper] [--quick] [--seed 0] [--placement 0]

Weight paper (Tables I and II, Figs. 5-7): nine groups a-i, each at its four Table I grasp
forces under disturbing forces of 1, 2 and 4 N, 12 trials per group, sensor noise on, a
different seed per trial; every method of ``features.estimate_mass`` on each trial.

Slip paper (Tables I-IV, Figs. 8-11 and the no-slip table): nine objects x disturbing
forces 1-4 N with d1^2 max, grip-force decline and detection time, and every row run
``TABLE_III_REPEATS`` more times for its spread; the refit of eq. 6 with
the paper's statistics and F-test; the fitted model on fresh 2 N trials (Table IV); and
no-slip trials (small knocks on a firm grasp, and pure load/unload of the grip).

Everything is read from ``envs.simulate_trial``'s FSR stream with ``features``; nothing is
post-processed.  Each trial's seed draws its sensor noise and when its knock starts (over
``KNOCK_JITTER_S``: the rig's striker is not synchronised with its acquisition card).  The
protocol's open choices are module constants below.  Same seed, same report.  Writes
``report.md``, ``weight_table.csv``, ``weight_trials.csv``, ``slip_table.csv``,
``slip_trials.csv``, ``slip_fit.json``, ``run.json`` and figures.
"""

from __future__ import annotations

import csv
import math
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.cli import USAGE_ERROR, ArgumentParser, error, git_commit, make_out_dir, out_holds_another_run, package_versions, progress_printer, write_json_atomic
from envs.disturbances import first_sample_reached
from envs.hand_model import FSR_TILT_DEG, GRAVITY_M_S2, MATERIALS, SAMPLE_PERIOD_S, CupParameters
from envs.trial import simulate_trial
from eval import PAPER_TABLES
from features import (
    MASS_METHODS, PAPER_A1, PAPER_A2, SLIP_THRESHOLD_D1SQ, SlipDetector, estimate_mass, fit_grip_decline, frequency_from_mass, haar_d1_energy, predict_grip_decline,
)  # fmt: skip

FS_HZ = 1.0 / SAMPLE_PERIOD_S
IMPULSE_TIME_S = 0.2  # the striker's hit starts this long into each recording (s) ...
# ... plus a time drawn from the trial's seed, uniform over this long (s).  The rig's striker
# is not synchronised with its acquisition card, so where a hit falls against the 1 kHz
# samples, and against the Haar transform's pairs of them, is left to chance.  Two samples
# span both pairings and every offset within a sample.
KNOCK_JITTER_S = 0.002
WEIGHT_TRIAL_S = 0.6  # long enough for the 8 + 256-sample window after the knock
WEIGHT_DISTURBANCES_N = (1.0, 2.0, 4.0)  # weight paper: each grasp force under 1, 2 and 4 N

SLIP_OBJECTS = (  # slip paper, Table I
    ("metal", 0.220),
    ("metal", 0.420),
    ("metal", 0.620),
    ("plastic", 0.235),
    ("plastic", 0.435),
    ("plastic", 0.635),
    ("paper", 0.105),
    ("paper", 0.265),
    ("paper", 0.315),
)
SLIP_DISTURBANCES_N = (1.0, 2.0, 3.0, 4.0)  # slip paper, Table II
# The slip paper grasps with "the grasping force of human hand, pre-measured": a light,
# human grasp.  Here: this factor over the least force that holds the cup statically.
SLIP_GRASP_FACTOR = 1.12
SLIP_TRIAL_S = 0.5
# Table III prints one trial per row; each row is run again with this many more trial seeds
# (another knock time and sensor noise each) for how much a row varies from trial to trial.
TABLE_III_REPEATS = 8
# Where the pads are placed on the wall's texture: a fraction of its wavelength (envs.simulate_trial's
# texture_phase), or "drawn" from each trial's seed, as a cup placed by hand would be.  Every trial is
# placed at --placement (0 by default, where the calibration was chosen); each Table III row's own
# trial (its seed, so its knock time and noise) is also run placed at each of these.
PLACEMENT_DRAWN = "drawn"
PLACEMENTS = (0.0, 0.25, 0.5, 0.75, PLACEMENT_DRAWN)
DECLINE_WINDOW_S = 0.1  # dF = pre-knock level minus the lowest reading this long after the slip onset
PRE_KNOCK_S = 0.05  # the pre-knock level is the mean over this long before the knock
VALIDATION_DISTURBANCE_N = 2.0  # Table IV: extra 2 N tests
# No-slip trials: knocks that a firm grasp holds, and pure loading/unloading of the grip.
NO_SLIP_GRASP_FACTOR = 2.5
NO_SLIP_DISTURBANCES_N = (0.5, 1.0)
LOAD_UNLOAD_FACTORS = (1.5, 2.5)  # ramp the grasp between these multiples of the holding force ...
LOAD_UNLOAD_S = 0.5  # ... over this long, up then down
F_TEST_ALPHA = 0.01


@dataclass(frozen=True)
class WeightGroup:
    material: str
    group: str
    stiffness_n_per_m: float
    mass_kg: float
    grasp_forces_n: tuple[float, ...]


_KNOCK_STREAM = 1  # the knock time's stream of a trial's seed
_TEXTURE_STREAM = 2  # the drawn placement's stream of a trial's seed


def knock_time_s(trial_seed: int) -> float:
    """When a trial's striker hit starts (s): ``IMPULSE_TIME_S`` plus a draw over ``KNOCK_JITTER_S``.

    Its own stream of the trial's seed, so the sensor noise that ``simulate_trial`` draws
    from the same seed is unchanged.
    """
    return IMPULSE_TIME_S + float(np.random.default_rng([trial_seed, _KNOCK_STREAM]).uniform(0.0, KNOCK_JITTER_S))


def texture_phase_drawn(trial_seed: int) -> float:
    """A placement on the wall's texture (a fraction of its wavelength) drawn from its own
    stream of the trial's seed, so the knock time and the noise are the seed's as before."""
    return float(np.random.default_rng([trial_seed, _TEXTURE_STREAM]).uniform(0.0, 1.0))


def placement_phase(placement: float | str, trial_seed: int) -> float:
    """The texture phase a trial is placed at: ``placement`` itself, or drawn from the seed."""
    return texture_phase_drawn(trial_seed) if placement == PLACEMENT_DRAWN else float(placement)


def placement_label(placement: float | str) -> str:
    """The placement as ``--placement`` takes it back: "drawn", or the fraction in full ("0" for 0)."""
    if placement == PLACEMENT_DRAWN:
        return PLACEMENT_DRAWN
    text = repr(float(placement))
    return text.removesuffix(".0")


def parse_placement(text: str) -> float | str:
    """``--placement``: a fraction of the texture's wavelength in [0, 1), or "drawn"."""
    if text == PLACEMENT_DRAWN:
        return PLACEMENT_DRAWN
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value < 1.0:
        raise ValueError(f"--placement must be a fraction of the texture's wavelength in [0, 1) or {PLACEMENT_DRAWN!r}, got {text!r}")
    return value + 0.0  # -0 is 0


def read_weight_groups() -> list[WeightGroup]:
    with (PAPER_TABLES / "weight_experiments.csv").open(newline="") as fh:
        return [
            WeightGroup(
                r["material"],
                r["group"],
                float(r["stiffness_ke_N_per_m"]),
                float(r["mass_kg"]),
                tuple(float(v) for v in r["grasp_forces_N"].split(";")),
            )
            for r in csv.DictReader(fh)
        ]


def read_csv(name: str) -> list[dict]:
    with (PAPER_TABLES / name).open(newline="") as fh:
        return list(csv.DictReader(fh))


# -- the weight paper -------------------------------------------------------------------


def run_weight_protocol(seed: int, quick: bool, progress, placement: float | str = 0.0) -> tuple[list[dict], list[dict]]:
    groups = read_weight_groups()
    printed = {r["group"]: r for r in read_csv("weight_results.csv")}
    trials = []
    plan = [(g, f, d) for g in groups for f in (g.grasp_forces_n[-1:] if quick else g.grasp_forces_n) for d in ((2.0,) if quick else WEIGHT_DISTURBANCES_N)]
    for index, (group, force, disturbance) in enumerate(plan):
        trial_seed = seed * 100_000 + index
        record = simulate_trial(
            group.material, group.mass_kg, force, disturbance, duration_s=WEIGHT_TRIAL_S, seed=trial_seed, impulse_time_s=knock_time_s(trial_seed),
            texture_phase=placement_phase(placement, trial_seed),
        )
        start = first_sample_reached(record.impulse_time_s, SAMPLE_PERIOD_S)
        row = {
            "material": group.material,
            "group": group.group,
            "true_mass_kg": group.mass_kg,
            "grasp_force_n": force,
            "disturbing_force_n": disturbance,
            "seed": trial_seed,
            "knock_s": record.impulse_time_s,
            "texture_phase": record.params["texture_phase"],
            "slipped": record.slip_onset_s is not None,
        }
        for method in MASS_METHODS:
            est = estimate_mass(record.fsr_n[start:], FS_HZ, group.stiffness_n_per_m, method=method)
            row[f"{method}_mass_kg"] = est.mass_kg
            row[f"{method}_quality"] = est.quality
        trials.append(row)
        progress(index + 1, len(plan), "weight")
    table = []
    for method in MASS_METHODS:
        for group in groups:
            estimates = np.array([t[f"{method}_mass_kg"] for t in trials if t["group"] == group.group])
            mean = float(np.mean(estimates))
            p = printed[group.group]
            paper_abs = float(p["abs_error_kg"])
            table.append(
                {
                    "method": method,
                    "material": group.material,
                    "group": group.group,
                    "true_mass_kg": group.mass_kg,
                    "mean_estimate_kg": mean,
                    "variance": float(np.mean((estimates - mean) ** 2)),  # over the trials, as the paper's eq. 7
                    "abs_error_kg": abs(group.mass_kg - mean),
                    "rel_error_pct": 100 * abs(group.mass_kg - mean) / group.mass_kg,
                    "paper_mean_estimate_kg": float(p["mean_estimate_kg"]),
                    "paper_rel_error_pct": 100 * paper_abs / group.mass_kg,  # recomputed from its delta and m
                    "n_trials": len(estimates),
                }
            )
    return trials, table


# -- the slip paper ---------------------------------------------------------------------


def eq7_zero_d1sq() -> float:
    """The d1^2 at which eq. 7's decline is 0: the paper's criterion counts a slip above it."""
    return math.exp(-PAPER_A2 / PAPER_A1)


def friction_decline_bound_n(mass_kg: float) -> float:
    """The largest FSR decline (N) that the wall friction alone can make on a straight wall.

    The thumb's FSR reads ``H cos(beta) + f sin(beta)`` (squeeze H, wall friction f on the
    thumb's side, FSR tilt beta).  Before a knock the thumb's side carries half the weight,
    and f cannot fall below zero unless the cup moves up past the pads, so a larger decline
    needs the squeeze itself to fall.
    """
    return math.sin(math.radians(FSR_TILT_DEG)) * mass_kg * GRAVITY_M_S2 / 2.0


def slip_trial(
    material: str, mass_kg: float, grasp_force_n, disturbance_n: float, seed: int, duration_s: float = SLIP_TRIAL_S, texture_phase: float = 0.0
) -> dict:
    """One trial read as the slip paper reads it: d1^2 max, grip decline, detection time."""
    record = simulate_trial(
        material, mass_kg, grasp_force_n, disturbance_n, duration_s=duration_s, seed=seed, impulse_time_s=knock_time_s(seed), texture_phase=texture_phase
    )
    fsr = record.fsr_n
    detector = SlipDetector(threshold=SLIP_THRESHOLD_D1SQ, fs_hz=FS_HZ, start_time_s=record.time_s[0])
    declared_at = None
    for x in fsr:
        if detector.update(x) and declared_at is None:
            declared_at = detector.onset_time_s
    d1sq = haar_d1_energy(fsr)
    peak_pair = record.slip_velocity_m_s[2 * int(np.argmax(d1sq)) :][:2]
    if record.impulse_time_s is not None:
        knock = first_sample_reached(record.impulse_time_s, SAMPLE_PERIOD_S)
        pre = float(fsr[max(0, knock - int(PRE_KNOCK_S * FS_HZ)) : knock].mean())
    else:
        pre = float(fsr[:50].mean())
    onset = record.slip_onset_s
    decline = None
    if onset is not None:
        first = int(round(onset * FS_HZ))
        decline = pre - float(fsr[first : first + int(DECLINE_WINDOW_S * FS_HZ)].min())
    return {
        "material": material,
        "mass_kg": mass_kg,
        "disturbing_force_n": disturbance_n,
        "seed": seed,
        "knock_s": record.impulse_time_s,
        "texture_phase": texture_phase,
        "texture_phase_at_rest": record.params["texture_phase_at_rest"],
        "slipped": onset is not None,
        "slip_onset_s": onset,
        "d1sq_max": float(d1sq.max()),
        "d1sq_max_while_sliding": bool(np.any(peak_pair != 0.0)),  # the cup slides past the pad in the d1^2 max pair
        "detected": declared_at is not None,
        "detection_ms": (declared_at - onset) * 1e3 if (declared_at is not None and onset is not None) else None,
        "delta_f_n": decline,
        "record": record,
    }


def run_slip_protocol(seed: int, quick: bool, progress, placement: float | str = 0.0) -> dict:
    printed = {(r["material"], float(r["mass_kg"]), float(r["disturbing_force_N"])): r for r in read_csv("slip_experiments.csv")}
    printed_validation = {(r["material"], float(r["mass_kg"])): r for r in read_csv("slip_model_validation.csv")}
    objects = SLIP_OBJECTS[::4] if quick else SLIP_OBJECTS
    disturbances = SLIP_DISTURBANCES_N[::3] if quick else SLIP_DISTURBANCES_N
    plan = [(m, mass, d) for m, mass in objects for d in disturbances]
    n_repeats = 2 if quick else TABLE_III_REPEATS
    n_no_slip = len(objects) * (len(NO_SLIP_DISTURBANCES_N) + 1) * (1 + n_repeats)
    n_steps = len(plan) * (1 + n_repeats + len(PLACEMENTS)) + len(objects) + n_no_slip

    def trial(material, mass, grasp, disturbance, trial_seed, **kwargs):
        return slip_trial(material, mass, grasp, disturbance, trial_seed, texture_phase=placement_phase(placement, trial_seed), **kwargs)

    step = 0
    trials, repeats, placements = [], [], []
    for index, (material, mass, disturbance) in enumerate(plan):
        grasp = SLIP_GRASP_FACTOR * CupParameters.from_material(material, mass).holding_force_n()
        row_seed = seed * 100_000 + 10_000 + index
        table_row = trial(material, mass, grasp, disturbance, row_seed)
        table_row["grasp_force_n"] = grasp
        p = printed[(material, mass, disturbance)]
        table_row.update(paper_d1sq_max=float(p["d1sq_max"]), paper_delta_f_n=float(p["grip_force_decline_N"]), paper_detection_ms=float(p["detection_time_ms"]))
        trials.append(table_row)
        step += 1
        progress(step, n_steps, "slip")
        for k in range(n_repeats):
            row = trial(material, mass, grasp, disturbance, seed * 100_000 + 40_000 + index * TABLE_III_REPEATS + k)
            row.update(grasp_force_n=grasp, kind=f"repeat {k + 1}")
            repeats.append(row)
            step += 1
            progress(step, n_steps, "slip")
        for at in PLACEMENTS:
            phase = placement_phase(at, row_seed)
            if phase == table_row["texture_phase"]:  # the row's own seed placed as the table was: that trial again
                row = {k: v for k, v in table_row.items() if not k.startswith("paper_")}
            else:
                row = slip_trial(material, mass, grasp, disturbance, row_seed, texture_phase=phase)
            row.update(grasp_force_n=grasp, kind=f"placement {placement_label(at)}")
            placements.append(row)
            step += 1
            progress(step, n_steps, "slip")
    fit_rows = [t for t in trials if t["slipped"] and t["delta_f_n"] is not None]
    fit = fit_grip_decline([t["d1sq_max"] for t in fit_rows], [t["delta_f_n"] for t in fit_rows]) if len(fit_rows) >= 3 else None
    validation = []
    for index, (material, mass) in enumerate(objects):
        grasp = SLIP_GRASP_FACTOR * CupParameters.from_material(material, mass).holding_force_n()
        row = trial(material, mass, grasp, VALIDATION_DISTURBANCE_N, seed * 100_000 + 20_000 + index)
        row["grasp_force_n"] = grasp
        if row["slipped"] and fit is not None:
            row["predicted_delta_f_n"] = float(fit.predict(row["d1sq_max"]))
            row["paper_model_delta_f_n"] = float(predict_grip_decline(row["d1sq_max"]))
        p = printed_validation.get((material, mass))
        if p:
            row["paper_d1sq"] = float(p["d1sq_max"])
            row["paper_measured_delta_f_n"] = float(p["grip_force_decline_col_calculated_N"])  # headings swapped in print
        validation.append(row)
        step += 1
        progress(step, n_steps, "slip")
    no_slip, no_slip_repeats = [], []
    for index, (material, mass) in enumerate(objects):
        holding = CupParameters.from_material(material, mass).holding_force_n()
        n = int(round(2 * LOAD_UNLOAD_S * FS_HZ))
        low, high = (f * holding for f in LOAD_UNLOAD_FACTORS)
        ramp = np.concatenate([np.linspace(low, high, n // 2), np.linspace(high, low, n - n // 2)])
        kinds = [(f"knock {d:g} N", NO_SLIP_GRASP_FACTOR * holding, d, SLIP_TRIAL_S, k) for k, d in enumerate(NO_SLIP_DISTURBANCES_N)]
        for kind, grasp, disturbance, duration_s, slot in (*kinds, ("load/unload", ramp, 0.0, n / FS_HZ, 9)):
            # Each no-slip trial is repeated as the Table III rows are, each repeat with its own seed.
            seeds = [seed * 100_000 + 30_000 + 10 * index + slot] + [seed * 100_000 + 50_000 + (10 * index + slot) * TABLE_III_REPEATS + r for r in range(n_repeats)]
            for r, trial_seed in enumerate(seeds):
                row = trial(material, mass, grasp, disturbance, trial_seed, duration_s=duration_s)
                row["kind"] = kind
                (no_slip if r == 0 else no_slip_repeats).append(row)
                step += 1
                progress(step, n_steps, "slip")
    return {
        "placement": placement_label(placement), "trials": trials, "repeats": repeats, "placements": placements, "fit": fit, "validation": validation,
        "no_slip": no_slip, "no_slip_repeats": no_slip_repeats,
    }  # fmt: skip


# -- figures ----------------------------------------------------------------------------


def plot_weight(trials: list[dict], out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    for material, figure in (("metal", 8), ("plastic", 9), ("paper", 10)):
        rows = [t for t in slip["trials"] if t["material"] == material and t["slipped"]]
        if not rows:
            continue
        t = max(rows, key=lambda r: r["disturbing_force_n"])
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
        ax_f.set_xlim(IMPULSE_TIME_S * 1e3 - 50, IMPULSE_TIME_S * 1e3 + 250)
        ax_f.set_title(f"{material} cup {t['mass_kg']} kg, {t['disturbing_force_n']:g} N knock (cf. slip paper Fig. {figure})")
        ax_f.legend(fontsize=7)
        ax_d.legend(fontsize=7)
        name = f"slip_{material}.png"
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        names.append(name)
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    paper = read_csv("slip_experiments.csv")
    px = np.array([float(r["d1sq_max"]) for r in paper])
    ax.plot(px, [float(r["grip_force_decline_N"]) for r in paper], "k^", ms=4, label="paper, Table III")
    sim = [t for t in slip["trials"] if t["slipped"] and t["delta_f_n"] is not None]
    ax.plot([t["d1sq_max"] for t in sim], [t["delta_f_n"] for t in sim], "o", ms=4, label="simulation")
    xs = np.geomspace(min([*px, *(t["d1sq_max"] for t in sim)]), max([*px, *(t["d1sq_max"] for t in sim)]), 100)
    ax.plot(xs, predict_grip_decline(xs), "k-", lw=0.8, label="eq. 7 (paper)")
    if slip["fit"] is not None:
        ax.plot(xs, slip["fit"].predict(xs), "C0-", lw=0.8, label=f"fit: {slip['fit'].a1:.4f} ln(d1^2) + {slip['fit'].a2:.4f}")
    ax.set_xscale("log")
    ax.set_xlabel("$d_1^2$ max")
    ax.set_ylabel("grip-force decline (N)")
    ax.set_title("Decline against vibration energy (cf. slip paper Fig. 11)")
    ax.legend(fontsize=7)
    fig.savefig(out / "fig11_decline.png", dpi=120)
    plt.close(fig)
    names.append("fig11_decline.png")
    names.append(plot_d1sq_classes(slip, out, plt))
    return names


def plot_d1sq_classes(slip: dict, out: Path, plt) -> str:
    """Every Table III trial that slips and every no-slip trial that holds (with their repeats),
    one row of points per knock or kind, against the threshold."""
    groups = [(f"slips, knock {d:g} N", [t for t in slip["trials"] + slip["repeats"] if t["slipped"] and t["disturbing_force_n"] == d]) for d in SLIP_DISTURBANCES_N]
    holds = [t for t in slip["no_slip"] + slip["no_slip_repeats"] if not t["slipped"]]
    groups += [(f"holds, {kind}", [t for t in holds if t["kind"] == kind]) for kind in dict.fromkeys(t["kind"] for t in holds)]
    groups = [(label, rows) for label, rows in groups if rows]
    fig, ax = plt.subplots(figsize=(7, 0.45 * len(groups) + 1.4), constrained_layout=True)
    jitter = np.random.default_rng(0)  # spreads the points of a row vertically, for the eye only
    colours = {"metal": "C7", "plastic": "C0", "paper": "C1"}
    for y, (label, rows) in enumerate(groups):
        for material, colour in colours.items():
            x = [max(t["d1sq_max"], 1e-6) for t in rows if t["material"] == material]
            ax.plot(x, y + jitter.uniform(-0.25, 0.25, len(x)), "o", ms=2.5, alpha=0.6, color=colour, label=material if y == 0 else None)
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


# -- report -----------------------------------------------------------------------------


def f_critical(alpha: float, dof: int) -> float:
    from scipy.stats import f

    return float(f.ppf(1.0 - alpha, 1, dof))


def run_info(seed: int, quick: bool, argv: list[str], placement: float | str = 0.0) -> dict:
    commit = git_commit()
    packages = package_versions(("prosgrasp", "mujoco", "numpy", "pywavelets", "numba", "gymnasium", "scipy", "matplotlib"))
    # The report names what determines its content; the output folder does not.
    label = placement_label(placement)
    reproduce = "python -m eval.paper" + (" --quick" if quick else "") + f" --seed {seed}" + ("" if label == "0" else f" --placement {label}")
    return {
        "command": "python -m eval.paper " + " ".join(argv), "reproduce": reproduce, "seed": seed, "quick": quick, "placement": label,
        "git_commit": commit, "python": platform.python_version(), "packages": packages,
    }  # fmt: skip


def _fmt(value, digits=4):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def write_report(out: Path, weight_trials, weight_table, slip, info, figures, elapsed_s: float) -> dict:
    with (out / "weight_table.csv").open("w", newline="") as fh:
        columns = ["method", "material", "group", "true_mass_kg", "mean_estimate_kg", "variance", "abs_error_kg", "rel_error_pct", "paper_mean_estimate_kg", "paper_rel_error_pct"]
        writer = csv.DictWriter(fh, columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(weight_table)
    with (out / "weight_trials.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, list(weight_trials[0]))
        writer.writeheader()
        writer.writerows(weight_trials)
    with (out / "slip_table.csv").open("w", newline="") as fh:
        columns = ["material", "mass_kg", "disturbing_force_n", "d1sq_max", "delta_f_n", "detection_ms", "paper_d1sq_max", "paper_delta_f_n", "paper_detection_ms"]
        writer = csv.DictWriter(fh, columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(slip["trials"])
    with (out / "slip_trials.csv").open("w", newline="") as fh:
        columns = [
            "set", "kind", "material", "mass_kg", "grasp_force_n", "disturbing_force_n", "seed", "knock_s", "texture_phase", "texture_phase_at_rest", "slipped", "slip_onset_s",
            "d1sq_max", "detected", "detection_ms", "delta_f_n",
        ]  # fmt: skip
        writer = csv.DictWriter(fh, columns, extrasaction="ignore")
        writer.writeheader()
        sets = (
            ("table_iii", slip["trials"]), ("table_iii_repeat", slip["repeats"]), ("table_iii_placement", slip["placements"]),
            ("table_iv", slip["validation"]), ("no_slip", slip["no_slip"]), ("no_slip_repeat", slip["no_slip_repeats"]),
        )  # fmt: skip
        for name, rows in sets:
            for row in rows:
                writer.writerow({"set": name, "kind": row.get("kind", "knock"), **row})
    fit = slip["fit"]
    fit_json = None
    if fit is not None:
        dof = fit.n - 2
        critical = f_critical(F_TEST_ALPHA, dof)
        fit_json = {
            "a1": fit.a1,
            "a2": fit.a2,
            "n": fit.n,
            "S": fit.total_ss,
            "U": fit.regression_ss,
            "Q": fit.residual_ss,
            "residual_std": fit.residual_std,
            "F": fit.f_statistic,
            "alpha": F_TEST_ALPHA,
            "F_critical": critical,
            "significant": fit.f_statistic > critical,
            "paper": {"a1": 0.3739, "a2": 1.9181, "S": 4.9523, "U": 4.7648, "Q": 0.1864, "residual_std": 0.07632, "F": 903.32, "F_critical_1_30": 7.56},
        }
    write_json_atomic(out / "slip_fit.json", fit_json)
    summary = summarize(weight_table, slip)
    write_json_atomic(out / "run.json", {**info, "elapsed_s": round(elapsed_s, 1), "summary": summary})

    lines = [
        "# The papers' experiments in simulation",
        "",
        f"`{info['reproduce']}` — seed {info['seed']}{' (quick subset)' if info['quick'] else ''}, commit `{info['git_commit']}`, "
        f"Python {info['python']}, " + ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v) + ".",
        "",
        "Every number below is read from the simulated FSR stream (`envs.simulate_trial`, noise on, one seed per trial) "
        "with `features`; the papers' printed numbers are beside them. The cups are the calibrated materials of "
        "`envs.hand_model.MATERIALS` (wall taper at the pads, and the striker's contact time on the rim): "
        + ", ".join(f"{m.name} {m.taper_deg:g}° and {m.striker_contact_s * 1e3:g} ms" for m in MATERIALS.values())
        + ".",
        "",
        "## Weight estimation (weight paper, Table II)",
        "",
        f"Each group: its four Table I grasp forces x disturbing forces {', '.join(f'{d:g}' for d in WEIGHT_DISTURBANCES_N)} N. "
        "m̄ is the mean estimate, σ² its variance over the trials (the paper's eq. 7), δ = |m − m̄|/m. The paper's δ is recomputed from its Δ and m.",
        "",
        "| method | group | material | m (kg) | m̄ (kg) | σ² | δ (%) | paper m̄ | paper δ (%) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in weight_table:
        lines.append(
            f"| {r['method']} | {r['group']} | {r['material']} | {r['true_mass_kg']:.3f} | {r['mean_estimate_kg']:.4f} | {r['variance']:.2e} | "
            f"{r['rel_error_pct']:.2f} | {r['paper_mean_estimate_kg']:.3f} | {r['paper_rel_error_pct']:.2f} |"
        )
    worst = worst_rel_error_pct(weight_table)
    lines += ["", "Worst group per method: " + ", ".join(f"{m} {worst[m]:.2f} %" for m in MASS_METHODS) + ".", ""]
    lines += [f"![](weight_{m}.png)" for m in ("metal", "plastic", "paper")]
    lines += [
        "",
        "## Slip detection (slip paper, Table III)",
        "",
        f"Grasp force: {SLIP_GRASP_FACTOR} x the least force that holds the cup (the paper used a pre-measured human grasp). "
        f"ΔF = FSR mean over {PRE_KNOCK_S * 1e3:.0f} ms before the knock minus its lowest value within {DECLINE_WINDOW_S * 1e3:.0f} ms after the true slip onset. "
        "Detection time = when `SlipDetector` declares the slip minus the true onset. "
        f"The friction-only bound is the largest decline the wall friction can make by itself (`friction_decline_bound_n`: sin {FSR_TILT_DEG:g}° x half the weight); "
        f"{summary['decline_over_friction_bound']['paper_rows_above']} of the paper's {summary['decline_over_friction_bound']['paper_rows']} declines exceed it, "
        f"and {summary['decline_over_friction_bound']['simulated_rows_above']} of the {summary['decline_over_friction_bound']['simulated_rows']} simulated ones: "
        "only a squeeze that falls can make more.",
        "",
        "| material | mass (kg) | F_d (N) | slipped | d1² max | paper | ΔF (N) | paper | friction-only bound (N) | detection (ms) | paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in slip["trials"]:
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {r['disturbing_force_n']:g} | {_fmt(r['slipped'])} | {r['d1sq_max']:.4f} | {r['paper_d1sq_max']:.4f} | "
            f"{_fmt(r['delta_f_n'])} | {r['paper_delta_f_n']:.4f} | {friction_decline_bound_n(r['mass_kg']):.4f} | {_fmt(r['detection_ms'], 0)} | {r['paper_detection_ms']:.0f} |"
        )
    repeated = summary["table_iii_repeated"]
    forces = sorted({t["disturbing_force_n"] for t in slip["trials"]})
    printed_rows = {(r["material"], r["mass_kg"], r["disturbing_force_n"]): r for r in slip["trials"]}
    lines += [
        "",
        "### Every row, repeated",
        "",
        f"The striker is not synchronised with the acquisition card, so each trial's knock starts at a time drawn from its seed over "
        f"{KNOCK_JITTER_S * 1e3:g} ms (`knock_s` in `slip_trials.csv`). Each row above is one such trial, as in the paper; here every row is run "
        f"{repeated['trials_per_row'] - 1} more times with other seeds. Over the {repeated['trials']} trials, {repeated['slipped']} slip and "
        f"{repeated['slips_detected']} of those are declared. Per object, the median over those of each row's {repeated['trials_per_row']} trials that slip, at "
        + " / ".join(f"{d:g}" for d in forces)
        + " N:",
        "",
        "| material | mass (kg) | d1² max, median | grows | paper d1² max | ΔF (N), median | grows | paper ΔF (N) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, v in repeated["by_object"].items():
        material, mass = key.split()
        paper_rows = [printed_rows[(material, float(mass), d)] for d in forces]
        paper_d1 = " / ".join(f"{r['paper_d1sq_max']:.4f}" for r in paper_rows)
        paper_df = " / ".join(f"{r['paper_delta_f_n']:.2f}" for r in paper_rows)
        lines.append(
            f"| {material} | {float(mass):.3f} | {' / '.join(_fmt(x) for x in v['median_d1sq_max'])} | {_fmt(v['d1sq_grows'])} | {paper_d1} | "
            f"{' / '.join(_fmt(x, 2) for x in v['median_delta_f_n'])} | {_fmt(v['decline_grows'])} | {paper_df} |"
        )
    placements = summary["texture_placements"]
    lines += [
        "",
        "### Where the pads rest on the wall's texture",
        "",
        "The wall's texture makes the friction limit swing along the wall (`texture_wavelength_m`, `friction_ripple`), and every trial "
        f"above places the pads at {describe_placement(slip['placement'])} (`--placement`). "
        "Here each row's own trial (same seed, knock time and noise) is placed at each of 0 (the mean friction, with a dip ahead; the "
        "placement the calibration was chosen at), a quarter, half and three quarters of a wavelength (0.5 also has the mean friction "
        "at rest, with an asperity ahead; 0.75 is the asperity's top), and at a placement "
        "drawn from its seed, as a cup placed by hand would be. A pad placed where the texture cannot hold the cup slides during the "
        "hand-over to where it can, so the table gives where the thumb's pad came to rest (a fraction of the wavelength). Slips per "
        "disturbing force "
        + " / ".join(f"{d:g}" for d in forces)
        + " N, and the median d1² max of those slips:",
        "",
        "| placement | thumb pad at rest | rows that slip | declared | dropped | slips by F_d | median d1² max of the slips by F_d |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, v in placements.items():
        lines.append(
            f"| {name} | {_fmt_phase_range(v['thumb_pad_at_rest'])} | {v['slipped']} of {v['rows']} | {v['slips_detected']} | {v['dropped']} | "
            f"{' / '.join(str(n) for n in v['slipped_by_disturbing_force'].values())} | "
            f"{' / '.join(_fmt(x) for x in v['median_d1sq_max_of_slips_by_disturbing_force'].values())} |"
        )
    lines += ["", "## The decline model refitted (eq. 6, F-test)", ""]
    if fit_json:
        lines.append(
            f"Simulation: ΔF = {fit_json['a1']:.4f} ln(d1²max) + {fit_json['a2']:.4f} on {fit_json['n']} slips; S = {fit_json['S']:.4f}, U = {fit_json['U']:.4f}, "
            f"Q = {fit_json['Q']:.4f}, σ = {fit_json['residual_std']:.4f}, F = {fit_json['F']:.1f} against F_{F_TEST_ALPHA}(1, {fit_json['n'] - 2}) = {fit_json['F_critical']:.2f} "
            f"({'significant' if fit_json['significant'] else 'not significant'} at α = {F_TEST_ALPHA}). Paper: a1 = 0.3739, a2 = 1.9181, S = 4.9523, U = 4.7648, Q = 0.1864, σ = 0.07632, F = 903.32."
        )
    else:
        lines.append("Too few slips with a decline to fit.")
    lines += ["", "![](fig11_decline.png)", "", "## The model on fresh 2 N trials (Table IV)", "", "| material | mass (kg) | slipped | d1² | ΔF measured | ΔF from the simulation's fit | ΔF from eq. 7 | paper d1² | paper ΔF |", "|---|---|---|---|---|---|---|---|---|"]
    for r in slip["validation"]:
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {_fmt(r['slipped'])} | {r['d1sq_max']:.4f} | {_fmt(r['delta_f_n'])} | {_fmt(r.get('predicted_delta_f_n'))} | "
            f"{_fmt(r.get('paper_model_delta_f_n'))} | {_fmt(r.get('paper_d1sq'))} | {_fmt(r.get('paper_measured_delta_f_n'))} |"
        )
    lines += [
        "",
        "## No-slip trials",
        "",
        f"Knocks of {', '.join(f'{d:g}' for d in NO_SLIP_DISTURBANCES_N)} N on a grasp of {NO_SLIP_GRASP_FACTOR} x the holding force, and the grasp ramped "
        f"between {LOAD_UNLOAD_FACTORS[0]} and {LOAD_UNLOAD_FACTORS[1]} x the holding force and back over {2 * LOAD_UNLOAD_S:g} s.",
        "",
        f"The paper's criterion is also the sign of eq. 7's ΔFt (above 0: slip), which is 0 at d1² = exp(-a2/a1) = {eq7_zero_d1sq():.5f}.",
        "",
        "| material | mass (kg) | trial | slipped | d1² max | crosses 0.01 | ΔFt from eq. 7 (N) | above 0 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in slip["no_slip"]:
        eq7 = float(predict_grip_decline(r["d1sq_max"])) if r["d1sq_max"] > 0 else None
        lines.append(
            f"| {r['material']} | {r['mass_kg']:.3f} | {r['kind']} | {_fmt(r['slipped'])} | {r['d1sq_max']:.5f} | {_fmt(r['d1sq_max'] > SLIP_THRESHOLD_D1SQ)} | "
            f"{_fmt(eq7)} | {_fmt(r['d1sq_max'] > eq7_zero_d1sq())} |"
        )
    separability = summary["slip_separability"]
    if "separable" in separability:
        lines += [
            "",
            "### Slips against the trials that hold",
            "",
            f"Every Table III trial that slips ({separability['slips']}, each row's trial and its repeats) against every no-slip trial that holds "
            f"({separability['holds']}, each one's trial and {TABLE_III_REPEATS if not info['quick'] else 2} repeats with other seeds). "
            f"At the paper's threshold, {separability['slips_at_or_below_threshold']} of the {separability['slips']} slips are at or below it and "
            f"{separability['holds_above_threshold']} of the {separability['holds']} trials that hold cross it. The lowest slip is {separability['lowest_slip_d1sq_max']:.4f} ({separability['lowest_slip']}), the highest hold "
            f"{separability['highest_hold_d1sq_max']:.4f} ({separability['highest_hold']}): "
            + (
                "every slip is above every hold, so some threshold separates them."
                if separability["separable"]
                else f"they overlap, so no threshold separates them; the best, {separability['best_threshold']:.4f}, still misclassifies "
                f"{separability['best_threshold_errors']} of the {separability['slips'] + separability['holds']} trials."
            ),
            "",
            "![](d1sq_classes.png)",
        ]
    lines += ["", "## Summary", ""]
    lines += [f"- {k}: {v}" for k, v in summary.items()]
    lines += ["", "## Figures", ""] + [f"![]({name})" for name in figures if name.startswith("slip_")]
    lines += ["", departures(summary, slip), ""]
    (out / "report.md").write_text("\n".join(lines))
    return summary


def _fmt_range(pair) -> str:
    return "n/a" if pair is None else f"{pair[0]:.2f}-{pair[1]:.2f}"


def departures(summary: dict, slip: dict) -> str:
    """The report's closing section, in words; its numbers come from this run."""
    trend = summary["table_iii_trend"]
    over = summary["decline_over_friction_bound"]
    shape = summary["table_iii_shape"]
    sin_tilt, cos_tilt = math.sin(math.radians(FSR_TILT_DEG)), math.cos(math.radians(FSR_TILT_DEG))
    tapers = {t["material"]: _taper_deg(t) for t in slip["trials"]}
    tapered = ", ".join(f"{m} {a:g}°" for m, a in sorted(tapers.items()))
    grows = [k for k, v in shape.items() if v["decline_grows"]]
    flat = [k for k, v in shape.items() if not v["decline_grows"]]
    by_force = summary["table_iii_by_disturbing_force"]
    by_force_grows = all(_non_decreasing([v[key] for v in by_force.values()]) for key in ("simulated_mean_delta_f_n", "simulated_median_d1sq_max"))
    d1_grows = [k for k, v in shape.items() if v["d1sq_grows"]]
    missed = [t for t in slip["trials"] if t["slipped"] and not t["detected"]]
    no_slip_top = max(slip["no_slip"], key=lambda r: r["d1sq_max"]) if slip["no_slip"] else None
    early = [t for t in slip["trials"] if t["detection_ms"] is not None and t["detection_ms"] < 0]
    lines = [
        "## Where the simulation departs from the rig",
        "",
        "The physics was calibrated against these protocols (the parameter set and its reasons are in",
        '`envs/hand_model.py`, "Calibration against the papers"); what it still does not reproduce:',
        "",
        f"- **ΔF grows with the disturbing force for {len(grows)} of the {len(shape)} objects** ({', '.join(grows) or 'none'}; "
        f"rank correlation with F_d {_fmt(trend['simulated']['delta_f_n'], 2)} over all slips here, {_fmt(trend['paper']['delta_f_n'], 2)} in Table III)"
        + (f"; not for {', '.join(flat)}. " if flat else ". ")
        + f"The FSR reads {cos_tilt:.2f} of the squeeze plus sin {FSR_TILT_DEG:g}° = {sin_tilt:.2f} of the wall friction on the thumb's side. "
        "On a straight wall a slip leaves the squeeze unchanged, and the friction, half the weight before the knock, cannot fall below "
        f"zero unless the cup moves up past the pads, so a slip takes off at most {sin_tilt:.2f} x half the weight (the table's "
        "friction-only bound). While the cup slips the friction dips between the wall's asperities, and any slip reaches the deepest "
        f"dip, so that part scales with the cup's weight more than with the knock. The cups' walls taper ({tapered}): a cup wedges in "
        "as it slides, the motor yields and the squeeze swings, by more for a harder knock, and the more the wall tapers. The simulated "
        "declines are "
        + (", ".join(f"{m} {_fmt_range(r)}" for m, r in over["simulated_by_material"].items()) or "none")
        + f" of the bound; the paper's are {_fmt_range(over['paper'])}, {over['paper_rows_above']} of its {over['paper_rows']} above it (by material: "
        + ", ".join(f"{m} {n}" for m, n in over["paper_rows_above_by_material"].items())
        + "). `results/calibration_search/` holds what other tapers and contact times do.",
        f"- **Over the {len(shape)} objects, the mean ΔF and the median d1² max {'grow' if by_force_grows else 'do not grow'} with every step of the "
        "disturbing force**: at "
        + ", ".join(by_force)
        + ", the mean ΔF is "
        + " → ".join(_fmt(v["simulated_mean_delta_f_n"], 2) for v in by_force.values())
        + " N (paper "
        + " → ".join(_fmt(v["paper_mean_delta_f_n"], 2) for v in by_force.values())
        + ") and the median d1² max "
        + " → ".join(_fmt(v["simulated_median_d1sq_max"], 3) for v in by_force.values())
        + " (paper "
        + " → ".join(_fmt(v["paper_median_d1sq_max"], 3) for v in by_force.values())
        + ").",
        f"- **d1² grows with the disturbing force only loosely** (rank correlation {_fmt(trend['simulated']['d1sq_max'], 2)} here, "
        f"{_fmt(trend['paper']['d1sq_max'], 2)} in the paper; growing for {len(d1_grows)} of the {len(shape)} objects). "
        f"Of the {summary['slip_trials_that_slipped']} slips, {summary['d1sq_max_while_sliding']} reach their d1² max in a pair of samples "
        "during which the cup slides past the thumb's pad, and the rest in one during which it is stuck, in the ring between or after "
        "its slides (while it slides, the wall's texture makes the friction vibrate at v/wavelength).",
    ]
    repeated = summary["table_iii_repeated"]
    if repeated["trials"]:
        not_d1 = [k for k, v in repeated["by_object"].items() if not v["d1sq_grows"]]
        not_df = [k for k, v in repeated["by_object"].items() if not v["decline_grows"]]
        undeclared = repeated["rows_with_undeclared_slips"]
        lines.append(
            f"- **A row of the table is one trial, and a trial depends on where the knock falls against the samples.** Each row run "
            f"{repeated['trials_per_row']} times (knock times drawn over {KNOCK_JITTER_S * 1e3:g} ms, and the noise): {repeated['slips_detected']} of "
            f"{repeated['slipped']} slips are declared"
            + (" (" + "; ".join(f"{k}: {v}" for k, v in undeclared.items()) + ")" if undeclared else "")
            + f". The medians over each row's trials grow with every step of the disturbing force for {repeated['objects_whose_median_d1sq_grows']} of the "
            f"{repeated['objects']} objects in d1² max" + (f" (not {', '.join(not_d1)})" if not_d1 else "")
            + f" and for {repeated['objects_whose_median_decline_grows']} in ΔF" + (f" (not {', '.join(not_df)})" if not_df else "")
            + ". The level-1 Haar transform is decimated: it sees only the change within each pair of samples, and a slip's sharpest "
            "change in the reading, where the cup breaks loose, lasts about a sample, so whether it falls within a pair or across two "
            "sets much of a trial's d1² max."
        )
    placements = summary["texture_placements"]
    if placements:
        as_run = placement_summary(slip["trials"])

        def counts(v):
            return f"{v['slipped']} of {v['rows']} rows slip ({' / '.join(str(n) for n in v['slipped_by_disturbing_force'].values())} at " + " / ".join(v["slipped_by_disturbing_force"]) + ")"

        each = "; ".join(f"placed {'by a draw from each trial' + chr(39) + 's seed' if name == PLACEMENT_DRAWN else 'at ' + name}, {counts(v)}" for name, v in placements.items())
        lines.append(
            f"- **Which knocks slip depends on where the pads rest on the wall's texture.** Every trial here places them at "
            f"{describe_placement(slip['placement'])} (the thumb's pad came to rest at {_fmt_phase_range(as_run['thumb_pad_at_rest'])}), "
            f"and there {counts(as_run)}. With each row's trial rerun: {each}. At phase 0.5 the friction at "
            "rest is the same, but a slide first runs up an asperity, which holds the cup against a light knock. A pad placed in a dip "
            "slides during the hand-over to where the texture holds it"
            + (
                f": placed at 0.25, the thumb's pad came to rest at {_fmt_phase_range(placements['0.25']['thumb_pad_at_rest'])}, and no pad placed by a draw came "
                f"to rest below {placements['drawn']['thumb_pad_at_rest'][0]:.2f}"
                if "0.25" in placements and "drawn" in placements
                else ""
            )
            + ". At this grasp, phase 0 is the edge of a dip: placed 0.05-0.45 of a wavelength, a pad slides to 0.48-0.68 "
            "(`results/placement_check/rest_phases.txt`). The texture's swing "
            "is large (the friction limit dips and rises by "
            + ", ".join(f"{m.name} {m.friction_ripple:.0%}" for m in MATERIALS.values())
            + " around its mean), and it is the slips' vibration here, so the calibration, chosen with every grasp placed at phase 0, "
            "holds for that placement only."
        )
    separability = summary["slip_separability"]
    if separability.get("separable") is False:
        lines.append(
            f"- **d1² max alone does not tell every slip from every trial that holds.** Over the Table III trials and their repeats and the no-slip "
            f"trials and theirs, the lowest slip is {separability['lowest_slip_d1sq_max']:.4f} ({separability['lowest_slip']}) and the highest hold "
            f"{separability['highest_hold_d1sq_max']:.4f} ({separability['highest_hold']}); the best threshold, {separability['best_threshold']:.4f}, "
            f"misclassifies {separability['best_threshold_errors']} of {separability['slips'] + separability['holds']}, and the paper's 0.01 misclassifies "
            f"{separability['slips_at_or_below_threshold'] + separability['holds_above_threshold']}. The slips that stay low are light knocks on the paper cups, "
            f"which ring at {_ring_hz_range('paper')} Hz; the holds that reach highest are knocks on the lightest metal and plastic cups (the metal cups ring at "
            f"{_ring_hz_range('metal')} Hz, the plastic ones at {_ring_hz_range('plastic')} Hz). The level-1 Haar transform sees the change within a pair of "
            "samples, which a faster ring makes larger at the same amplitude; that the overlap comes from this is a reading of the numbers, not a measurement."
        )
    if missed:
        lines.append(
            f"- **{len(missed)} {'slip is' if len(missed) == 1 else 'slips are'} not declared.** "
            + "; ".join(
                f"{t['material']} {t['mass_kg']:.3f} kg at {t['disturbing_force_n']:g} N slides at up to {-t['record'].slip_velocity_m_s.min() * 1e3:.0f} mm/s, d1² {t['d1sq_max']:.4f}"
                for t in missed
            )
            + "."
        )
    if no_slip_top is not None:
        crossing = [r for r in slip["no_slip"] if r["d1sq_max"] > SLIP_THRESHOLD_D1SQ]
        verdict = f"{len(crossing)} of the {len(slip['no_slip'])} no-slip trials {'crosses' if len(crossing) == 1 else 'cross'} the threshold" if crossing else "no no-slip trial crosses the threshold, but it is close"
        above_zero = [r for r in slip["no_slip"] if r["d1sq_max"] > eq7_zero_d1sq()]
        by_eq7 = (
            f" By the sign of eq. 7's ΔFt, the paper's own criterion, {len(above_zero)} of the {len(slip['no_slip'])} no-slip trials would count as slips "
            f"(d1² above {eq7_zero_d1sq():.4f}: " + "; ".join(f"{r['material']} {r['mass_kg']:.3f} kg, {r['kind']}, {r['d1sq_max']:.4f}" for r in above_zero) + ")."
            if above_zero
            else f" By the sign of eq. 7's ΔFt, the paper's own criterion, none would count as a slip (d1² at most {eq7_zero_d1sq():.4f})."
        )
        lines.append(
            f"- **Knocks that do not slip the cup ring.** {verdict[0].upper() + verdict[1:]}: the largest d1² is {no_slip_top['d1sq_max']:.4f} "
            f"({no_slip_top['material']} {no_slip_top['mass_kg']:.3f} kg, {no_slip_top['kind']}). The cup's ring reaches the tilted FSR, "
            "and the level-1 Haar transform passes part of it, the more the higher the ring's frequency." + by_eq7
        )
    if early:
        lines.append(
            f"- **{len(early)} {'slip is' if len(early) == 1 else 'slips are'} declared before the true onset** (by up to {-min(t['detection_ms'] for t in early):.0f} ms): "
            "the threshold is crossed while the cup wedges in, before it has slid the 20 µm that define the onset."
        )
    lines += [
        f"- **The FSR's reading includes part of the weight.** Its axis is tilted {FSR_TILT_DEG:g}° up under the cup, so at rest it reads "
        f"{cos_tilt:.2f} of the squeeze plus {sin_tilt:.2f} of the thumb side's share of the weight (on a tapered wall the normal load adds "
        "its own share). The papers' grasp forces are applied here as the squeeze.",
        "- **Detection time** is counted from the true onset of sliding (20 µm past the pads); the paper counts from its own judgement "
        "of the onset.",
    ]
    return "\n".join(lines)


def worst_rel_error_pct(weight_table) -> dict[str, float]:
    """Each method's largest group relative error (%), unrounded."""
    return {m: max(r["rel_error_pct"] for r in weight_table if r["method"] == m) for m in MASS_METHODS}


def summarize(weight_table, slip) -> dict:
    worst = worst_rel_error_pct(weight_table)
    slipped = [t for t in slip["trials"] if t["slipped"]]
    detection = [t["detection_ms"] for t in slipped if t["detection_ms"] is not None]
    no_slip_cross = sum(1 for r in slip["no_slip"] if r["d1sq_max"] > SLIP_THRESHOLD_D1SQ)
    shape = {}
    for material, mass in sorted({(t["material"], t["mass_kg"]) for t in slip["trials"]}):
        rows = sorted((t for t in slip["trials"] if t["material"] == material and t["mass_kg"] == mass), key=lambda t: t["disturbing_force_n"])
        d1 = [t["d1sq_max"] if t["slipped"] else None for t in rows]  # a row that held is no slip's d1^2: it grows with no step
        df = [t["delta_f_n"] for t in rows]
        shape[f"{material} {mass}"] = {"d1sq_grows": _non_decreasing(d1), "decline_grows": _non_decreasing(df)}
    repeated = table_iii_repeated(slip)
    printed = read_csv("slip_experiments.csv")
    # (decline, mass) pairs for the friction-only bound, simulated and printed, by material.
    declined = [t for t in slipped if t["delta_f_n"] is not None]
    simulated_declines = [(t["delta_f_n"], t["mass_kg"]) for t in declined]
    simulated_by_material = {m: [(t["delta_f_n"], t["mass_kg"]) for t in declined if t["material"] == m] for m in sorted({t["material"] for t in declined})}
    printed_by_material = {
        m: [(float(r["grip_force_decline_N"]), float(r["mass_kg"])) for r in printed if r["material"] == m] for m in sorted({r["material"] for r in printed})
    }
    printed_declines = [(float(r["grip_force_decline_N"]), float(r["mass_kg"])) for r in printed]
    return {
        "weight_worst_rel_error_pct": {m: round(v, 3) for m, v in worst.items()},
        "slip_trials": len(slip["trials"]),
        "slip_trials_that_slipped": len(slipped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        "d1sq_max_while_sliding": sum(1 for t in slipped if t["d1sq_max_while_sliding"]),
        "median_detection_ms": float(np.median(detection)) if detection else None,
        "no_slip_trials": len(slip["no_slip"]),
        "no_slip_trials_that_slipped": sum(1 for r in slip["no_slip"] if r["slipped"]),
        "no_slip_trials_crossing_threshold": no_slip_cross,
        "no_slip_trials_with_eq7_above_zero": sum(1 for r in slip["no_slip"] if r["d1sq_max"] > eq7_zero_d1sq()),
        "table_iii_shape": shape,
        "table_iii_repeated": repeated,
        "texture_placements": texture_placements(slip),
        "slip_separability": slip_separability(slip),
        # Declines over the largest the friction alone can make on a straight wall (above 1: the squeeze fell).
        "decline_over_friction_bound": {
            "simulated": _ratio_range(simulated_declines),
            "simulated_by_material": {m: _ratio_range(rows) for m, rows in simulated_by_material.items()},
            "simulated_rows": len(simulated_declines),
            "simulated_rows_above": _rows_above(simulated_declines),
            "simulated_rows_above_by_material": {m: f"{_rows_above(rows)} of {len(rows)}" for m, rows in simulated_by_material.items()},
            "paper": _ratio_range(printed_declines),
            "paper_rows": len(printed_declines),
            "paper_rows_above": _rows_above(printed_declines),
            "paper_rows_above_by_material": {m: f"{_rows_above(rows)} of {len(rows)}" for m, rows in printed_by_material.items()},
        },
        # Rank correlation with the disturbing force over the slipped trials, simulated and printed.
        "table_iii_trend": {
            "simulated": {
                "d1sq_max": _spearman([t["disturbing_force_n"] for t in slipped], [t["d1sq_max"] for t in slipped]),
                "delta_f_n": _spearman([t["disturbing_force_n"] for t in slipped if t["delta_f_n"] is not None], [t["delta_f_n"] for t in slipped if t["delta_f_n"] is not None]),
            },
            "paper": {
                "d1sq_max": _spearman([float(r["disturbing_force_N"]) for r in printed], [float(r["d1sq_max"]) for r in printed]),
                "delta_f_n": _spearman([float(r["disturbing_force_N"]) for r in printed], [float(r["grip_force_decline_N"]) for r in printed]),
            },
        },
        # The table's shape over the objects run: at each disturbing force, the mean decline and the median d1^2 max,
        # simulated and printed for the same objects.
        "table_iii_by_disturbing_force": {
            f"{d:g} N": {
                "simulated_mean_delta_f_n": _mean_or_none(t["delta_f_n"] for t in slipped if t["disturbing_force_n"] == d),
                "paper_mean_delta_f_n": _mean_or_none(t["paper_delta_f_n"] for t in slip["trials"] if t["disturbing_force_n"] == d),
                "simulated_median_d1sq_max": _median_or_none(t["d1sq_max"] for t in slipped if t["disturbing_force_n"] == d),
                "paper_median_d1sq_max": _median_or_none(t["paper_d1sq_max"] for t in slip["trials"] if t["disturbing_force_n"] == d),
            }
            for d in sorted({t["disturbing_force_n"] for t in slip["trials"]})
        },
    }


def table_iii_repeated(slip: dict) -> dict:
    """Table III over every trial of each row (its own and the repeats): how many slips are
    declared, and per object the median d1^2 max and the median decline over the row's trials
    that slipped, at each disturbing force, and whether they grow."""
    rows = slip["trials"] + slip["repeats"]
    slipped = [t for t in rows if t["slipped"]]
    grouped = {}  # (material, mass) -> disturbing force -> the row's trials, in the table's order
    for t in rows:
        grouped.setdefault((t["material"], t["mass_kg"]), {}).setdefault(t["disturbing_force_n"], []).append(t)
    undeclared = {}
    by_object = {}
    for (material, mass), by_force in grouped.items():
        at = [by_force[d] for d in sorted(by_force)]
        for trials in at:
            row_slips = [t for t in trials if t["slipped"]]
            declared = sum(1 for t in row_slips if t["detected"])
            if declared < len(row_slips):
                undeclared[f"{material} {mass} kg at {trials[0]['disturbing_force_n']:g} N"] = f"{declared} of {len(row_slips)} declared"
        d1 = [_median_or_none(t["d1sq_max"] for t in trials if t["slipped"]) for trials in at]
        df = [_median_or_none(t["delta_f_n"] for t in trials if t["delta_f_n"] is not None) for trials in at]
        by_object[f"{material} {mass}"] = {
            "median_d1sq_max": d1,
            "median_delta_f_n": df,
            "d1sq_grows": _non_decreasing(d1),
            "decline_grows": _non_decreasing(df),
        }
    return {
        "trials_per_row": len(rows) // len(slip["trials"]) if slip["trials"] else 0,
        "trials": len(rows),
        "slipped": len(slipped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        "objects": len(by_object),
        "objects_whose_median_d1sq_grows": sum(1 for v in by_object.values() if v["d1sq_grows"]),
        "objects_whose_median_decline_grows": sum(1 for v in by_object.values() if v["decline_grows"]),
        "rows_with_undeclared_slips": undeclared,
        "by_object": by_object,
    }


def texture_placements(slip: dict) -> dict:
    """Table III's own trials (one per row, each with its seed) rerun at each of ``PLACEMENTS``
    on the wall's texture: where the thumb's pad came to rest, how many slip, are declared and
    drop, and the median d1^2 max of the slips, at each disturbing force."""
    groups = {}
    for t in slip["placements"]:
        groups.setdefault(t["kind"].removeprefix("placement "), []).append(t)
    return {name: placement_summary(rows) for name, rows in groups.items()}


def placement_summary(rows: list[dict]) -> dict:
    """One placement's Table III trials, as ``texture_placements`` gives them."""
    forces = sorted({t["disturbing_force_n"] for t in rows})
    slipped = [t for t in rows if t["slipped"]]
    rest = [t["texture_phase_at_rest"] for t in rows]
    return {
        "rows": len(rows),
        "thumb_pad_at_rest": [min(rest), max(rest)],  # where the hand-over left it, a fraction of the wavelength
        "slipped": len(slipped),
        "dropped": sum(1 for t in rows if t["record"].dropped),
        "slips_detected": sum(1 for t in slipped if t["detected"]),
        "slipped_by_disturbing_force": {f"{d:g} N": sum(1 for t in slipped if t["disturbing_force_n"] == d) for d in forces},
        "median_d1sq_max_of_slips_by_disturbing_force": {f"{d:g} N": _median_or_none(t["d1sq_max"] for t in slipped if t["disturbing_force_n"] == d) for d in forces},
    }


def best_threshold(slip_d1sq, hold_d1sq) -> dict:
    """The d1^2 threshold that misclassifies the fewest trials, a slip being declared when its
    d1^2 max exceeds it: a slip at or below it, or a trial that holds above it, is an error.
    The candidates are 0 and every value given; of tied ones, the lowest."""
    slips, holds = np.sort(np.asarray(slip_d1sq, dtype=float)), np.sort(np.asarray(hold_d1sq, dtype=float))
    candidates = np.unique(np.concatenate([[0.0], slips, holds]))
    errors = np.searchsorted(slips, candidates, side="right") + (len(holds) - np.searchsorted(holds, candidates, side="right"))
    best = int(np.argmin(errors))
    return {"threshold": float(candidates[best]), "errors": int(errors[best])}


def slip_separability(slip: dict) -> dict:
    """How well d1^2 max alone tells the Table III trials that slip (each row's own trial and
    its repeats) from the no-slip trials that hold (each one's own and its repeats)."""
    slips = [t for t in slip["trials"] + slip["repeats"] if t["slipped"]]
    holds = [t for t in slip["no_slip"] + slip["no_slip_repeats"] if not t["slipped"]]
    if not slips or not holds:
        return {"slips": len(slips), "holds": len(holds)}
    lowest = min(slips, key=lambda t: t["d1sq_max"])
    highest = max(holds, key=lambda t: t["d1sq_max"])
    best = best_threshold([t["d1sq_max"] for t in slips], [t["d1sq_max"] for t in holds])
    return {
        "slips": len(slips),
        "holds": len(holds),
        "slips_at_or_below_threshold": sum(1 for t in slips if t["d1sq_max"] <= SLIP_THRESHOLD_D1SQ),
        "holds_above_threshold": sum(1 for t in holds if t["d1sq_max"] > SLIP_THRESHOLD_D1SQ),
        "lowest_slip_d1sq_max": lowest["d1sq_max"],
        "lowest_slip": f"{lowest['material']} {lowest['mass_kg']:.3f} kg, knock {lowest['disturbing_force_n']:g} N",
        "highest_hold_d1sq_max": highest["d1sq_max"],
        "highest_hold": f"{highest['material']} {highest['mass_kg']:.3f} kg, {highest['kind']}",
        "separable": lowest["d1sq_max"] > highest["d1sq_max"],
        "best_threshold": best["threshold"],
        "best_threshold_errors": best["errors"],
    }


def _fmt_phase_range(pair) -> str:
    low, high = pair
    return f"{low:.2f}" if round(low, 2) == round(high, 2) else f"{low:.2f}-{high:.2f}"


def describe_placement(label: str) -> str:
    """A placement's ``placement_label``, in words."""
    if label == PLACEMENT_DRAWN:
        return "a placement drawn from each trial's seed"
    if label == "0":
        return "phase 0, where the friction is its mean and a slide first runs into a dip"
    return f"phase {label} of the texture's wavelength"


def _ring_hz_range(material: str) -> str:
    """The range of the slip paper's cups of one material's ringing frequencies (Hz)."""
    k_e = MATERIALS[material].stiffness_n_per_m
    hz = [frequency_from_mass(mass, k_e) for m, mass in SLIP_OBJECTS if m == material]
    return f"{min(hz):.0f}-{max(hz):.0f}"


def _non_decreasing(series) -> bool:
    return None not in series and all(b >= a for a, b in zip(series, series[1:]))


def _mean_or_none(values) -> float | None:
    values = [v for v in values if v is not None]
    return round(float(np.mean(values)), 4) if values else None


def _median_or_none(values) -> float | None:
    values = [v for v in values if v is not None]
    return round(float(np.median(values)), 4) if values else None


def _taper_deg(trial: dict) -> float:
    return float(trial["record"].params["cup"]["taper_deg"])


def _rows_above(declines_and_masses) -> int:
    """How many (decline_n, mass_kg) pairs exceed friction_decline_bound_n."""
    return sum(1 for d, m in declines_and_masses if d > friction_decline_bound_n(m))


def _ratio_range(declines_and_masses) -> list[float] | None:
    """[min, max] of decline / friction_decline_bound_n over (decline_n, mass_kg) pairs."""
    ratios = [d / friction_decline_bound_n(m) for d, m in declines_and_masses]
    return [round(min(ratios), 3), round(max(ratios), 3)] if ratios else None


def _spearman(x, y) -> float | None:
    """Spearman's rank correlation (None for fewer than three pairs, or where it is undefined)."""
    if len(x) < 3:
        return None
    from scipy.stats import spearmanr

    rho = float(spearmanr(x, y).statistic)
    return None if math.isnan(rho) else round(rho, 3)  # nan: one of them is constant


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = ArgumentParser(prog="python -m eval.paper", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--out", type=Path, default=None,
        help="report folder (default: runs/paper/seed<N>[-quick][-placement<P>]); one that holds another run (other --seed, --quick or --placement) is refused",
    )  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="a small subset of every protocol (for tests)")
    parser.add_argument("--seed", type=int, default=0, help="base seed; each trial gets its own seed from it")
    parser.add_argument(
        "--placement", default="0", help="where every trial places the pads on the cup wall's texture: a fraction of its wavelength in [0, 1), or 'drawn' from each trial's seed"
    )
    args = parser.parse_args(argv)
    if args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    try:
        placement = parse_placement(args.placement)
    except ValueError as exc:
        return error(str(exc))
    label = placement_label(placement)
    if args.out is None:
        args.out = Path("runs/paper") / (f"seed{args.seed}" + ("-quick" if args.quick else "") + ("" if label == "0" else f"-placement{label}"))
    identity = {"seed": args.seed, "quick": args.quick, "placement": label}
    # Reports from before --placement existed were all placed at 0.
    if out_holds_another_run(args.out, "python -m eval.paper", identity, defaults={"placement": "0"}) or not make_out_dir(args.out):
        return USAGE_ERROR
    started = time.monotonic()
    progress = progress_printer("trials")
    weight_trials, weight_table = run_weight_protocol(args.seed, args.quick, progress, placement)
    slip = run_slip_protocol(args.seed, args.quick, progress, placement)
    figures = plot_weight(weight_trials, args.out) + plot_slips(slip, args.out)
    info = run_info(args.seed, args.quick, argv, placement)
    summary = write_report(args.out, weight_trials, weight_table, slip, info, figures, time.monotonic() - started)
    for key, value in summary.items():
        if key != "table_iii_shape":
            print(f"{key}: {value}")
    print(f"wrote {args.out / 'report.md'} ({time.monotonic() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
